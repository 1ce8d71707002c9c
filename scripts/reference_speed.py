"""The object controller's tick in Rust against the NumPy reference the tests check it with:
both called from Python on the same random inputs (tests/test_object_reference.py builds them),
µs per call and their ratio. The Rust figure includes the binding's conversion of the inputs;
the tick inside the closed loop pays none of it (`dualarm bench`). Prints JSON; docs/speed.md
quotes it.

    cd tests && ../.venv/bin/python ../scripts/reference_speed.py
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

TESTS = Path(__file__).resolve().parent.parent / "tests"
sys.path.insert(0, str(TESTS))

from reference import object_ref as ref  # noqa: E402
from test_object_reference import call_library, random_inputs  # noqa: E402


def per_call_us(f: object, inputs: list, repeats: int = 5) -> float:
    """The median over `repeats` of the mean µs per call of `f` over `inputs`."""
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        for inp in inputs:
            f(inp)
        samples.append(1e6 * (time.perf_counter() - start) / len(inputs))
    return float(np.median(samples))


def main() -> None:
    rng = np.random.default_rng(7)
    inputs = [random_inputs(rng) for _ in range(200)]
    numpy_us = per_call_us(ref.object_controller_tick, inputs)
    rust_us = per_call_us(call_library, inputs)
    print(
        json.dumps(
            {
                "numpy_reference_us": numpy_us,
                "rust_through_binding_us": rust_us,
                "ratio": numpy_us / rust_us,
                "calls": len(inputs),
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
