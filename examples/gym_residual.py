"""Learns a residual on top of CMC that lowers the internal force of `paper` when one valve
loses 30 % of its flow: the cross-entropy method on a linear policy, with numpy alone.

    python examples/gym_residual.py --iterations 20 --out curve.json --plot curve.png

The policy is residual = clip(W f + b, ±0.2), f the observation's pose errors (m, rad, × 100)
and wrist wrenches (kN); each candidate (W, b) is scored by its whole episode's
``internal_force_rms_n`` (a terminated episode scores its RMS plus 10 kN), all candidates of an
iteration stepped together by the vector environment. docs/gym.md shows a full run's curve.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

import dualarm
from dualarm.gym import CarryVectorEnv

#: Arm 1's J2 valve passes 70 % of its flow from 2 s to the end of the 12 s path.
FAULT = 'kind = "valve_flow_drop"\nstart = 2.0\nduration = 10.0\narm = 1\njoint = 2\nsize = 0.7'
#: The search's initial spread of each weight, and the floor that keeps it searching: a
#: residual of 0.01 is 1 % of a valve's opening, already felt in the squeeze.
INITIAL_STD = 2e-3
MIN_STD = 1e-4
#: What a terminated episode adds to its score (N).
TERMINATED_PENALTY = 1e4


def scenario(duration: float | None) -> dualarm.Scenario:
    """`paper` with the fault, shortened to `duration` seconds when given."""
    # Without the valve check, which rescales the lossy valve's model 47 ms in (docs/theory.md
    # §2.7): the residual is to learn what a machine without it leaves to CMC's gradient laws.
    s = dualarm.Scenario.from_toml(
        f'extends = "paper"\n[monitor]\nvalve_check = false\n[[faults]]\n{FAULT}\n'
    )
    return s.with_overrides({"trajectory.duration": duration}) if duration else s


def features(obs: np.ndarray, names: list[str]) -> np.ndarray:
    """The policy's inputs for rows of observations: pose errors × 100 and wrist wrenches in kN."""
    error = [i for i, n in enumerate(names) if n.startswith("error.")]
    wrist = [i for i, n in enumerate(names) if ".wrist." in n]
    return np.concatenate([100.0 * obs[:, error], 1e-3 * obs[:, wrist]], axis=1)


def scores(vec: CarryVectorEnv, policies: np.ndarray, bound: float) -> np.ndarray:
    """Each policy's episode score (N), one environment each, stepped together."""
    obs, _ = vec.reset(seed=0)
    names = vec.observation_names
    done = np.zeros(vec.num_envs, dtype=bool)
    score = np.zeros(vec.num_envs)
    while not done.all():
        f = features(obs, names)
        w, b = policies[:, :, :-1], policies[:, :, -1]
        action = np.clip(np.einsum("nij,nj->ni", w, f) + b, -bound, bound)
        # An environment already done is reset by the next step: its action is ignored.
        action[done] = 0.0
        obs, _, terminated, truncated, _ = vec.step(action)
        # Read as each episode ends: the next step resets its environment.
        for i in np.flatnonzero((terminated | truncated) & ~done):
            rms = vec.envs[i].metrics()["internal_force_rms_n"]
            score[i] = rms + TERMINATED_PENALTY * terminated[i]
        done |= terminated | truncated
    return score


def learn(
    iterations: int, population: int, elite: int, duration: float | None, seed: int
) -> dict[str, object]:
    """The cross-entropy method's run: per iteration the best and the mean score, and the
    score of the mean policy (iteration 0: the zero residual, plain CMC)."""
    rng = np.random.default_rng(seed)
    s = scenario(duration)
    vec = CarryVectorEnv(population, scenario=s, action="residual")
    bound = float(vec.single_action_space.high[0])
    n_features = features(np.zeros((1, len(vec.observation_names))), vec.observation_names).shape[1]
    shape = (14, n_features + 1)
    mean, std = np.zeros(shape), np.full(shape, INITIAL_STD)
    baseline = float(scores(vec, np.zeros((population, *shape)), bound)[0])
    curve = [
        {
            "iteration": 0,
            "mean_policy_n": baseline,
            "best_n": baseline,
            "population_mean_n": baseline,
        }
    ]
    print(f"iteration  0: zero residual (CMC alone) {baseline:8.3f} N")
    for it in range(1, iterations + 1):
        candidates = mean + std * rng.standard_normal((population, *shape))
        candidates[0] = mean
        score = scores(vec, candidates, bound)
        best = candidates[np.argsort(score)[:elite]]
        mean, std = best.mean(axis=0), best.std(axis=0) + MIN_STD
        curve.append(
            {
                "iteration": it,
                "mean_policy_n": float(score[0]),
                "best_n": float(score.min()),
                "population_mean_n": float(score.mean()),
            }
        )
        print(
            f"iteration {it:2d}: previous mean policy {score[0]:8.3f} N, best {score.min():8.3f} N"
        )
    final = float(scores(vec, np.broadcast_to(mean, (population, *shape)).copy(), bound)[0])
    print(f"final mean policy {final:8.3f} N against {baseline:8.3f} N for CMC alone")
    return {
        "scenario": "paper",
        "fault": FAULT,
        "duration_s": duration,
        "population": population,
        "elite": elite,
        "seed": seed,
        "baseline_n": baseline,
        "final_n": final,
        "curve": curve,
    }


def plot(run: dict, out: Path) -> None:
    """The learning curve: internal-force RMS against iteration."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    fig = Figure(figsize=(6, 3.5), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    it = [c["iteration"] for c in run["curve"]]
    ax.plot(it, [c["best_n"] for c in run["curve"]], "o-", label="best candidate")
    ax.plot(it, [c["population_mean_n"] for c in run["curve"]], "s--", label="population mean")
    ax.axhline(run["baseline_n"], color="k", lw=1, label="CMC alone")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("iteration")
    ax.set_ylabel("internal force RMS [N]")
    ax.set_title("CEM residual on CMC, paper, arm 1 J2 valve at 70 % flow")
    ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(out)


def main(argv: list[str] | None = None) -> dict[str, object]:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--iterations", type=int, default=20)
    p.add_argument("--population", type=int, default=16)
    p.add_argument("--elite", type=int, default=4)
    p.add_argument("--duration", type=float, default=None, help="shorten the 12 s path (s)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=None, help="the curve as JSON")
    p.add_argument("--plot", type=Path, default=None, help="the curve as a PNG (matplotlib)")
    a = p.parse_args(argv)
    if not 1 <= a.elite <= a.population:
        p.error(f"--elite: must be from 1 to --population ({a.population}), got {a.elite}")
    run = learn(a.iterations, a.population, a.elite, a.duration, a.seed)
    if a.out:
        a.out.write_text(json.dumps(run, indent=2) + "\n")
    if a.plot:
        plot(run, a.plot)
    return run


if __name__ == "__main__":
    main()
