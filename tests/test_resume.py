"""Resuming a run (docs/usage.md): a run saved part way (`Result.save` keeps its state as exact
bits) continues in a new process, `dualarm.resume` or `dualarm run --resume DIR`, to its
scenario's end, with the log and metrics of the uninterrupted run bit for bit: under PC, CMC
and the single arm's VDC, with faults active at the saved tick, a decimated log and a streamed
one. A folder without a state, or with a state edited or of another run, is refused by name."""

from __future__ import annotations

import json
import threading
from pathlib import Path

import numpy as np
import pytest

import dualarm
from dualarm import cli, simulation
from dualarm.errors import ResultFileError

NOISE = "[sensors]\nencoder_noise = 1e-5\npressure_noise = 1e4\nforce_noise = 2.0\n"
# Faults that change the plant's parameters and hold readings, active at the saved tick (700).
FAULTS = """
[[faults]]
kind = "valve_flow_drop"
start = 0.5
duration = 0.5
arm = 1
joint = 2
size = 0.5
[[faults]]
kind = "supply_drop"
start = 0.6
duration = 0.3
size = 150e5
[[faults]]
kind = "mass_added"
start = 0.65
duration = 1.0
size = 20.0
[[faults]]
kind = "encoder_freeze"
start = 0.68
duration = 0.2
arm = 2
joint = 4
[[faults]]
kind = "wrist_noise"
start = 0.3
duration = 0.6
size = 5.0
"""


def _scenario(base: str, extra: str = "") -> dualarm.Scenario:
    text = f'extends = "{base}"\n[trajectory]\nduration = 1.2\n{NOISE}{extra}'
    return dualarm.Scenario.from_toml(text)


def _same(a: dualarm.Result, b: dualarm.Result) -> None:
    """The same log bit for bit, and the same metrics (the wall time aside), estimates and
    warnings."""
    assert a.arrays.keys() == b.arrays.keys()
    for name, x in a.arrays.items():
        assert x.shape == b.arrays[name].shape, name
        assert np.array_equal(x.view(np.uint64), b.arrays[name].view(np.uint64)), name
    drop = {"wall_s"}
    want = {k: v for k, v in b.summary.items() if k not in drop}
    got = {k: v for k, v in a.summary.items() if k not in drop}
    assert json.dumps(got) == json.dumps(want)  # NaN-safe, exact (repr of floats)
    assert (a.estimates, a.warnings, a.completed) == (b.estimates, b.warnings, b.completed)


def _partial(scenario: dualarm.Scenario, controller: str | None, ticks: int, out: Path) -> Path:
    run = dualarm.Run(scenario, controller=controller)
    assert run.advance(ticks) == ticks
    result = run.result()
    assert result.state is not None and result.state.tick == ticks and not result.completed
    result.save(out)
    return out


CASES = [
    ("paper", "pc", FAULTS),
    ("paper", "cmc", FAULTS + "[log]\nevery = 3\n"),
    ("single-arm-circle", None, ""),
]


@pytest.mark.parametrize(("base", "controller", "extra"), CASES)
def test_a_resumed_run_ends_as_the_uninterrupted_run_bit_for_bit(
    tmp_path: Path, base: str, controller: str | None, extra: str
) -> None:
    scenario = _scenario(base, extra)
    whole = dualarm.Simulator(scenario).run(controller=controller, progress=False)
    assert whole.completed and whole.state is None
    path = _partial(scenario, controller, 700, tmp_path / "run")
    assert Path(f"{path}.state.npz").is_file()
    loaded = dualarm.Result.load(path)
    assert loaded.state is not None and loaded.state.names == dualarm.Result.load(path).state.names
    resumed = dualarm.resume(path, progress=False)
    assert resumed.state is None
    _same(resumed, whole)


def test_a_run_resumed_twice_ends_as_the_uninterrupted_run(tmp_path: Path) -> None:
    scenario = _scenario("paper", FAULTS)
    whole = dualarm.Simulator(scenario).run(controller="cmc", progress=False)
    path = _partial(scenario, "cmc", 300, tmp_path / "run")
    stop = _StopAfter(2)
    again = dualarm.resume(path, progress=False, stop=stop)
    assert again.state is not None and again.state.tick == 300 + 2 * simulation.CHUNK
    again.save(path, overwrite=True)
    _same(dualarm.resume(path, progress=False), whole)


class _StopAfter(threading.Event):
    """A stop event that is set once it has been asked `checks` times: the run stops between
    chunks at a tick known in advance."""

    def __init__(self, checks: int) -> None:
        super().__init__()
        self.left = checks

    def is_set(self) -> bool:
        self.left -= 1
        return self.left < 0


def test_a_streamed_run_interrupted_streams_on_and_joins_as_the_uninterrupted_log(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # A chunk file per 250 ticks, so that the interrupted run leaves several behind.
    monkeypatch.setattr(simulation, "STREAM_TICKS", simulation.CHUNK)
    scenario = _scenario("paper", FAULTS)
    whole = dualarm.Simulator(scenario).run(controller="pc", progress=False)
    folder = tmp_path / "streamed"
    first = dualarm.Simulator(scenario).run(
        controller="pc", progress=False, stream_to=folder, stop=_StopAfter(3)
    )
    assert not first.completed and first.chunks == [f"log-{i:05d}.npz" for i in range(3)]
    resumed = dualarm.resume(folder / "run", progress=False)
    assert resumed.completed and resumed.chunks == [f"log-{i:05d}.npz" for i in range(5)]
    assert not (folder / "run.state.npz").exists()
    _same(dualarm.Result.load(folder / "run"), whole)


def test_dualarm_run_resume_continues_the_folder_it_is_given(tmp_path: Path) -> None:
    scenario = _scenario("paper", FAULTS)
    whole = dualarm.Simulator(scenario).run(controller="cmc", progress=False)
    folder = tmp_path / "out"
    _partial(scenario, "cmc", 450, folder / "run")
    assert cli.main(["run", "--resume", str(folder), "--no-plots"]) == 0
    _same(dualarm.Result.load(folder / "run"), whole)
    metrics = json.loads((folder / "metrics.json").read_text())
    assert metrics["completed"] is True
    assert not (folder / "run.state.npz").exists()


def test_resume_refuses_what_it_cannot_continue(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scenario = _scenario("paper")
    done = tmp_path / "done"
    dualarm.Simulator(scenario).run(controller="pc", progress=False).save(done / "run")
    with pytest.raises(ResultFileError, match=r"run\.json: no saved state to resume \(the run"):
        dualarm.resume(done / "run")
    assert cli.main(["run", "--resume", str(done)]) == cli.BAD_INPUT
    assert "no saved state" in capsys.readouterr().err
    assert cli.main(["run", "paper", "--resume", str(done)]) == cli.BAD_INPUT
    assert "without SCENARIO" in capsys.readouterr().err
    assert cli.main(["run", "--resume", str(tmp_path / "empty")]) == cli.BAD_INPUT
    assert "run.json" in capsys.readouterr().err

    pc = _partial(scenario, "pc", 200, tmp_path / "pc" / "run")
    cmc = _partial(scenario, "cmc", 200, tmp_path / "cmc" / "run")
    state = Path(f"{pc}.state.npz")
    with np.load(state) as data:
        names, words = data["names"], data["words"].copy()
    words[5] ^= 1
    np.savez(state, names=names, words=words)
    with pytest.raises(ResultFileError, match="pc/run.state.npz: does not match .*checksum"):
        dualarm.resume(pc)
    state.write_bytes(Path(f"{cmc}.state.npz").read_bytes())
    with pytest.raises(ResultFileError, match="checksum"):
        dualarm.resume(pc)


def test_the_bits_of_another_run_are_refused_naming_the_entry() -> None:
    scenario = _scenario("paper")
    names, words = dualarm.Run(scenario, controller="pc").snapshot().bits()
    assert words.dtype == np.uint64 and len(names) == len(words) == len(set(names))
    with pytest.raises(ValueError, match="saved state: not of this run: entry"):
        dualarm.Run(scenario, controller="cmc").snapshot().with_bits(names, words)
    with pytest.raises(ValueError, match="names for"):
        dualarm.Run(scenario, controller="pc").snapshot().with_bits(names[:-1], words)


def test_a_rapier_run_is_refused_naming_the_engine(tmp_path: Path) -> None:
    scenario = _scenario("paper", '[plant]\nengine = "rapier"\nlumped_cylinders = true\n')
    run = dualarm.Run(scenario, controller="cmc")
    run.advance(5)
    result = run.result()
    assert result.state is None
    result.save(tmp_path / "run")
    with pytest.raises(ResultFileError, match="plant.engine"):
        dualarm.resume(tmp_path / "run")
