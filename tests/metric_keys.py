"""The metric keys of each kind of run, from the declarations the runs compute them with."""

import dualarm

INFO = dualarm.metric_info()


def reported_by(controller: str) -> frozenset[str]:
    """The keys a run under `controller` reports."""
    return frozenset(k for k, v in INFO.items() if controller in v["runs"])


#: The keys every run reports, whatever its controller.
SHARED = reported_by("vdc") & reported_by("pc") & reported_by("cmc")
