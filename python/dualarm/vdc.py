"""The controller's equations, callable one by one: the same Rust functions the controllers use.

Spatial algebra (``u_transform``), the rigid-body regressor of VDC (``body_regressor``,
``body_parameters``), the projection of the parameter update (``projection``), the grasp-wrench
algebra of the paper's eqs. 7, 12 and 26 (``grasp_wrenches``, ``internal_wrench``,
``optimal_internal_wrench``), and the actuator regressors with the inverse valve map
(``cylinder_regressor``, ``valve_regressor``, ``inverse_valve_map``; ``geometry`` is the tuple
``(A_a, A_b, stroke, V_0a, V_0b, p_S, p_R, transition_pressure)``), and one tick of the object
controller of compliance motion control (``object_controller_tick``: eqs. 12, 14–22, 27 and the
θ̂_O update, from a state in mid-run).
"""

from dualarm._core import (
    body_parameters,
    body_regressor,
    cylinder_regressor,
    grasp_wrenches,
    internal_wrench,
    inverse_valve_map,
    object_controller_tick,
    optimal_internal_wrench,
    projection,
    u_transform,
    valve_regressor,
)

__all__ = [
    "body_parameters",
    "body_regressor",
    "cylinder_regressor",
    "grasp_wrenches",
    "internal_wrench",
    "inverse_valve_map",
    "object_controller_tick",
    "optimal_internal_wrench",
    "projection",
    "u_transform",
    "valve_regressor",
]
