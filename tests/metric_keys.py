"""The metric keys every run shares (issue 4's definitions), for the tests of each kind of run."""

SHARED = frozenset(
    {
        "position_error_max_m",
        "position_error_rms_m",
        "orientation_error_max_deg",
        "orientation_error_rms_deg",
        "valve_saturation_fraction",
        "wall_s",
    }
)
