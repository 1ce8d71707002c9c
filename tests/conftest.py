"""Make ``tests/`` importable so the tests can ``import reference.hydraulics_ref``, make
hypothesis deterministic, so that a CI run can be reproduced exactly, share two short runs
of a moving machine between the tests that draw or record it, and give the Ctrl-C tests Python's
own SIGINT handler."""

import signal
import sys
from pathlib import Path

import pytest
from hypothesis import settings

import dualarm

sys.path.insert(0, str(Path(__file__).resolve().parent))

settings.register_profile("deterministic", derandomize=True, database=None)
settings.load_profile("deterministic")

# A moving start (a short hold, then the circle) keeps the runs short and the machine in motion.
MOVING = {"trajectory.duration": 0.6, "trajectory.hold": 0.1}


@pytest.fixture(scope="session")
def moving_cmc() -> dualarm.Result:
    """0.6 s of paper under CMC, moving from 0.1 s."""
    scenario = dualarm.Scenario.load("paper").with_overrides(MOVING)
    return dualarm.Simulator(scenario).run("cmc", progress=False)


@pytest.fixture(scope="session")
def moving_vdc() -> dualarm.Result:
    """0.6 s of single-arm-circle under VDC, moving from 0.1 s."""
    scenario = dualarm.Scenario.load("single-arm-circle").with_overrides(MOVING)
    return dualarm.Simulator(scenario).run(progress=False)


@pytest.fixture
def ctrl_c_handled():
    """Python's Ctrl-C handler for the test's duration. A test runner started in the background
    (``make test &``) inherits SIGINT ignored, and ``_thread.interrupt_main`` then does nothing."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    # None: a handler installed outside Python, which cannot be put back from here.
    if previous is not None:
        signal.signal(signal.SIGINT, previous)
