"""examples/gym_residual.py runs (docs/gym.md): two iterations of its learner on a shortened
path, as a smoke test; the full run's curve is docs/figures/gym-residual.json."""

import importlib.util
import json
from pathlib import Path

import pytest

pytest.importorskip("gymnasium")

ROOT = Path(__file__).resolve().parents[1]


def _example():
    spec = importlib.util.spec_from_file_location("gym_residual", ROOT / "examples/gym_residual.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_two_iterations_run_and_write_their_curve(tmp_path):
    example = _example()
    out = tmp_path / "curve.json"
    args = ["--iterations", "2", "--population", "4", "--elite", "2", "--duration", "3"]
    run = example.main([*args, "--out", str(out)])
    assert json.loads(out.read_text()) == run
    assert [c["iteration"] for c in run["curve"]] == [0, 1, 2]
    # The mean policy of iteration 1 is the zero residual: CMC alone, the baseline again.
    assert run["curve"][1]["mean_policy_n"] == run["baseline_n"]
    # The fault's internal force under CMC: hundreds of newtons, where the fault-free path
    # stays near 30 N RMS; a finite score for every candidate.
    assert 100 < run["baseline_n"] < 1000
    assert all(0 < c["best_n"] <= c["population_mean_n"] for c in run["curve"])


def test_docs_quote_the_full_runs_curve():
    run = json.loads((ROOT / "docs/figures/gym-residual.json").read_text())
    page = (ROOT / "docs/gym.md").read_text()
    assert run["duration_s"] is None and len(run["curve"]) == 21
    assert run["curve"][0]["mean_policy_n"] == run["baseline_n"]
    lower = 100 * (1 - run["final_n"] / run["baseline_n"])
    quoted = (
        f"from {run['baseline_n']:.1f} N under\nCMC alone to {run['final_n']:.1f} N for the "
        f"final mean policy, {lower:.0f} % lower"
    )
    assert quoted in page


def test_a_bad_elite_is_refused_naming_the_option(capsys):
    with pytest.raises(SystemExit):
        _example().main(["--elite", "9", "--population", "4"])
    assert "--elite" in capsys.readouterr().err
