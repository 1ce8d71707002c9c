"""Instructions per plant period, controller tick and closed-loop tick, counted by callgrind
(``dualarm bench --instructions``): unlike times, counts do not vary with the machine's load.

A child process of this interpreter, with the build of the core this package loads, runs
``_core.instruction_batch`` for each quantity twice, `n` and `2 n` times, under
``valgrind --tool=callgrind``, collecting inside that function only and dumping after each call;
each count is the difference of its two dumps over `n`, so that the set-up, counted in both,
cancels. Without valgrind on PATH the counts are None and the reason says why. Where valgrind
cannot run the x86-64-v3 core (valgrind 3.19 stops on one of its instructions with SIGILL), the
portable core is counted instead (``DUALARM_CORE=portable``), and ``instructions_build`` and the
reason say so.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

from dualarm._core import Scenario, __build__

#: The quantities counted, and how many of each the shorter batch runs.
BATCHES: dict[str, int] = {"plant_period": 100, "control_tick": 200, "closed_loop_tick": 200}

_FUNCTION = "dualarm_sim::speed::instruction_batch"

_CHILD = """
import sys
from dualarm._core import Scenario, instruction_batch
scenario = Scenario.load(sys.argv[1])
for what, n in zip(sys.argv[3::2], sys.argv[4::2]):
    instruction_batch(scenario, sys.argv[2], what, int(n))
"""


def _totals(path: Path) -> int:
    for line in path.read_text().splitlines():
        if line.startswith("totals:"):
            return int(line.split()[1])
    raise RuntimeError(f"callgrind wrote no totals into {path.name}")


def count(scenario: Scenario | str = "paper", controller: str = "cmc") -> dict[str, object]:
    """``plant_period_instructions``, ``control_tick_instructions`` and
    ``closed_loop_tick_instructions`` of `controller` on `scenario` (None each without valgrind),
    ``instructions_build`` (the build counted), ``instructions_reason`` (None, or why the counts
    are missing or of another build than the one loaded) and ``instructions_batches``, the shorter
    batch of each."""
    names = [f"{what}_instructions" for what in BATCHES]
    valgrind = shutil.which("valgrind")
    if valgrind is None:
        return {
            **dict.fromkeys(names),
            "instructions_build": None,
            "instructions_reason": "valgrind is not on PATH",
            "instructions_batches": BATCHES,
        }
    build, reason = __build__, None
    with tempfile.TemporaryDirectory(prefix="dualarm-callgrind-") as tmp:
        folder = Path(tmp)
        if isinstance(scenario, str) and not scenario.endswith(".toml"):
            source = scenario
        else:
            s = Scenario.load(scenario) if isinstance(scenario, str) else scenario
            source = str(folder / "scenario.toml")
            Path(source).write_text(s.to_toml())
        totals, failure = _counts(valgrind, folder, source, controller, build)
        if failure is not None and failure.returncode == -signal.SIGILL and build != "portable":
            reason = (
                f"valgrind cannot run the {build} core (an illegal instruction): "
                "the portable core was counted"
            )
            build = "portable"
            totals, failure = _counts(valgrind, folder, source, controller, build)
        if failure is not None:
            raise RuntimeError(
                f"the counting child failed ({failure.returncode}): "
                f"{failure.stderr.strip()[-2000:]}"
            )
    out: dict[str, object] = {}
    for k, (name, n) in enumerate(zip(names, BATCHES.values(), strict=True)):
        out[name] = round((totals[2 * k + 1] - totals[2 * k]) / n)
    out["instructions_build"] = build
    out["instructions_reason"] = reason
    out["instructions_batches"] = BATCHES
    return out


def _counts(
    valgrind: str, folder: Path, source: str, controller: str, build: str
) -> tuple[list[int], subprocess.CompletedProcess[str] | None]:
    """The dumps' totals of one counting child on the core `build`, or the failed child."""
    for old in folder.glob("cg.out*"):
        old.unlink()
    args = []
    for what, n in BATCHES.items():
        args += [what, str(n), what, str(2 * n)]
    done = subprocess.run(
        [
            valgrind,
            "--tool=callgrind",
            f"--toggle-collect={_FUNCTION}",
            f"--dump-after={_FUNCTION}",
            f"--callgrind-out-file={folder / 'cg.out'}",
            sys.executable,
            "-c",
            _CHILD,
            source,
            controller,
            *args,
        ],
        capture_output=True,
        text=True,
        env={**os.environ, "DUALARM_CORE": build},
    )
    if done.returncode != 0:
        return [], done
    dumps = sorted(folder.glob("cg.out.*"), key=lambda p: int(p.name.rsplit(".", 1)[1]))
    totals = [_totals(p) for p in dumps]
    if len(totals) != 2 * len(BATCHES):
        raise RuntimeError(f"callgrind dumped {len(totals)} counts, expected {2 * len(BATCHES)}")
    return totals, None
