"""Make ``tests/`` importable so the tests can ``import reference.hydraulics_ref``, and make
hypothesis deterministic, so that a CI run can be reproduced exactly."""

import sys
from pathlib import Path

from hypothesis import settings

sys.path.insert(0, str(Path(__file__).resolve().parent))

settings.register_profile("deterministic", derandomize=True, database=None)
settings.load_profile("deterministic")
