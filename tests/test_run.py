"""dualarm.Run from Python: stepping, snapshots and restores (issue: see the closed loop).

The Rust tests hold every controller's restore to the uninterrupted run bit for bit; these hold
the Python surface to the same contract, and check what the snapshot's vector names."""

from __future__ import annotations

import numpy as np
import pytest

import dualarm

SHORT = {"trajectory.duration": 2.3}


def _paper() -> dualarm.Scenario:
    return dualarm.Scenario.load("paper").with_overrides(SHORT)


def _same(a: dualarm.Result, b: dualarm.Result) -> None:
    assert a.arrays.keys() == b.arrays.keys()
    for name, x in a.arrays.items():
        assert x.shape == b.arrays[name].shape, name
        assert np.array_equal(x.view(np.uint64), b.arrays[name].view(np.uint64)), name
    for key, x in a.summary.items():
        if key != "wall_s":
            assert x == b.summary[key] or (x != x and b.summary[key] != b.summary[key]), key


@pytest.mark.parametrize("controller", ["pc", "cmc"])
def test_a_restored_run_ends_as_the_uninterrupted_run_bit_for_bit(controller: str) -> None:
    scenario = _paper()
    whole = dualarm.Simulator(scenario).run(controller=controller, progress=False)
    run = dualarm.Run(scenario, controller=controller)
    assert run.advance(2100) == 2100 and run.time == pytest.approx(2.1)
    snap = run.snapshot()
    assert (snap.tick, len(snap)) == (2100, len(snap.names))
    run.advance(10**6)
    assert run.finished
    _same(run.result(), whole)
    run.restore(snap)
    assert run.ticks == 2100 and not run.finished
    run.advance(10**6)
    _same(run.result(), whole)


def test_the_single_arm_restores_too() -> None:
    scenario = dualarm.Scenario.load("single-arm-circle").with_overrides(SHORT)
    whole = dualarm.Simulator(scenario).run(progress=False)
    run = dualarm.Run(scenario)
    run.advance(700)
    snap = run.snapshot()
    run.advance(10**6)
    run.restore(snap)
    run.advance(10**6)
    _same(run.result(), whole)


def test_the_vector_is_named_and_a_perturbed_copy_changes_that_state_alone() -> None:
    run = dualarm.Run(_paper(), controller="cmc")
    run.advance(1500)
    snap = run.snapshot()
    names, v = snap.names, snap.vector
    assert len(names) == len(set(names)) == v.shape[0]
    for name in ("arm1.J2.p_a", "arm2.J7.spool", "object.rotation[x]", "cmc.theta_O[0]"):
        assert name in names, name
    assert not any(".J0." in n or "arm0" in n or "arm3" in n for n in names)
    i = names.index("arm1.J2.p_a")
    assert 1e5 < v[i] < 4e7  # a chamber pressure in Pa
    assert names.index("cmc.theta_O[0]") > i  # the plant's part first
    same = snap.with_vector(v)
    assert np.array_equal(same.vector.view(np.uint64), v.view(np.uint64))
    w = v.copy()
    w[i] += 1e5
    changed = snap.with_vector(w).vector
    diff = np.flatnonzero(changed != v)
    assert diff.tolist() == [i] and changed[i] == v[i] + 1e5
    # The perturbed copy restored: the next tick differs from the unperturbed one.
    ahead = dualarm.Run(_paper(), controller="cmc")
    ahead.advance(1500)
    ahead.restore(snap.with_vector(w))
    ahead.advance(1)
    run.advance(1)
    assert ahead.snapshot().vector[i] != run.snapshot().vector[i]


def test_a_vector_of_the_wrong_length_or_another_runs_snapshot_is_refused() -> None:
    run = dualarm.Run(_paper(), controller="cmc")
    run.advance(10)
    snap = run.snapshot()
    with pytest.raises(ValueError, match="vector"):
        snap.with_vector(snap.vector[:-1])
    other = dualarm.Run(_paper(), controller="pc")
    with pytest.raises(ValueError, match="snapshot"):
        other.restore(snap)
    assert other.ticks == 0
