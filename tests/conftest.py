"""Make ``tests/`` importable so the tests can ``import reference.hydraulics_ref``."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
