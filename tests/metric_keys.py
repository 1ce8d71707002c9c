"""The metric keys of each kind of run: written out here, and checked against the declarations
the runs compute them with (test_simulator.py), so that dropping or renaming a metric fails."""

import dualarm

INFO = dualarm.metric_info()

#: The keys every run reports, whatever its controller.
SHARED = frozenset(
    {
        "position_error_max_m",
        "position_error_rms_m",
        "orientation_error_max_deg",
        "orientation_error_rms_deg",
        "valve_saturation_fraction",
        "wall_s",
        "position_error_step_window_max_m",
        "position_error_max_excl_step_m",
        "orientation_error_max_excl_step_deg",
        "position_error_z_mean_hold_m",
        "position_error_z_mean_motion_m",
        "ramp_in_s",
        "true_mass_kg",
    }
)


def reported_by(controller: str) -> frozenset[str]:
    """The keys a run under `controller` reports, from the declarations."""
    return frozenset(k for k, v in INFO.items() if controller in v["runs"])
