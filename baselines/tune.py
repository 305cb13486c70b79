"""Tune the default gains of the baselines and write ``baselines/gains.json``.

    python -m baselines.tune            # about a minute on 2 cores; --dry-run prints only

Method (deterministic, no random search):

* Task: the default ``SupercavDepth-v0`` (20 ms, 4 s, random start about trim).
* Training seeds ``TRAIN_SEEDS`` (64 episodes) pick the gains; held-out seeds ``TEST_SEEDS``
  (100 episodes, disjoint) report them. The tests use seeds 0..99, disjoint from both.
* Objective: the mean over episodes of the RMS depth error (m, `baselines.rollout`), subject to
  no α-limit termination and a margin: worst |α| (1 ms samples) ≤ ALPHA_MARGIN · α_S on every
  training episode. Infeasible gain sets score +inf.
* Search: a log-spaced grid about the linear design of docs/model.md §5 (k_P = 7.2955e-3 rad/m,
  T_D = 9.1194e-3 rad·s/m, 1/T_I = 1.4591e-3 rad/(m·s)), then a second, finer grid about the
  best point (``REFINE`` factor per axis). Every gain set of a grid runs on every training seed
  at once (`baselines.rollout.simulate`, the native vector env on the same core).
  - `PID`: k_P, T_D, 1/T_I.
  - `SignSwitchingPID`: Δk on a grid up to the bound (30); only the direction of (k_P, T_D, 1/T_I)
    matters inside sgn, so k_P is fixed at the linear design's value and T_D (of θ, rad/rad) and
    1/T_I are searched.
  - `PI`: not tuned. The paper's result is that no (k_P, 1/T_I) pair stabilises the loop; the
    tuner checks it on the nominal linear model discretised at the control period (largest
    closed-loop |z| over a 41 × 41 log grid, reported) and keeps the tuned PID's k_P and 1/T_I,
    the same loop without its derivative.
"""

from __future__ import annotations

import argparse
import datetime
import itertools
import json
import math
import sys
import time
import warnings
from typing import Any, Callable

import gymnasium as gym
import numpy as np

import supercav_env  # noqa: F401  (registers the environment)
from supercav_env import dynamics

from .controllers import PID, NominalModel, RelayAmplitudeWarning, SignSwitchingPID
from .gains import GAINS_FILE
from .rollout import simulate

TRAIN_SEEDS = tuple(range(1000, 1064))
TEST_SEEDS = tuple(range(2000, 2100))
ALPHA_MARGIN = 0.9
"""-: a tuned controller keeps worst |α| ≤ ALPHA_MARGIN · α_S on every training episode."""
LINEAR_DESIGN = {"k_p": 7.2955e-3, "t_d": 9.1194e-3, "k_i": 1.4591e-3}
"""The PID of docs/model.md §5 (closed-loop poles −5.644 ± 40.699j, −0.563 ± 0.704j, −0.277)."""
REFINE = 1.5
"""Ratio between neighbouring points of the second grid (the first uses factors of 2)."""
MAX_COLUMNS = 40000
"""Episodes simulated in one batch (memory: a few hundred MB at most)."""


def _grid(centre: float, ratio: float, n: int) -> np.ndarray:
    """n log-spaced values centred on ``centre`` with neighbouring ratio ``ratio``."""
    return centre * ratio ** (np.arange(n) - (n - 1) / 2)


def evaluate(build: Callable[[dict[str, np.ndarray]], Any], env: gym.Env,
             points: list[dict[str, float]], seeds: tuple[int, ...]) -> list[dict[str, float]]:
    """Batch summary (`Rollout.summary` plus ``objective``) of every gain set on ``seeds``."""
    out: list[dict[str, float]] = []
    chunk = max(1, MAX_COLUMNS // len(seeds))
    for lo in range(0, len(points), chunk):
        part = points[lo:lo + chunk]
        gains = {k: np.repeat([p[k] for p in part], len(seeds)) for k in part[0]}
        rollout = simulate(build(gains), env, seeds, repeat=len(part))
        m = rollout.metrics()
        for j in range(len(part)):
            sl = slice(j * len(seeds), (j + 1) * len(seeds))
            rms = m["rms_depth_error"][sl]
            worst = float(np.max(m["worst_alpha_ratio"][sl]))
            n_limit = int(np.sum(m["alpha_limit"][sl]))
            feasible = n_limit == 0 and worst <= ALPHA_MARGIN
            out.append({
                "objective": float(np.mean(rms)) if feasible else math.inf,
                "rms_depth_error_mean": float(np.mean(rms)),
                "rms_depth_error_std": float(np.std(rms)),
                "worst_alpha_ratio": worst,
                "alpha_limit_count": n_limit,
                "final_abs_depth_error_max": float(np.max(m["final_abs_depth_error"][sl])),
                "switches_per_second_mean": float(np.mean(m["switches_per_second"][sl])),
            })
    return out


def search(build: Callable[[dict[str, np.ndarray]], Any], env: gym.Env,
           axes: dict[str, np.ndarray], fine: dict[str, float], n_fine: int
           ) -> tuple[dict[str, float], dict[str, float], int]:
    """Coarse grid over ``axes``, then a finer grid of n_fine points per axis about the best
    (neighbouring ratio ``fine[name]``; a ratio of 1 keeps that gain). Returns (best gains, their
    training summary, number of gain sets tried)."""
    points = [dict(zip(axes, vals)) for vals in itertools.product(*axes.values())]
    scores = evaluate(build, env, points, TRAIN_SEEDS)
    best = int(np.argmin([s["objective"] for s in scores]))
    if not math.isfinite(scores[best]["objective"]):
        raise RuntimeError("no feasible gain set on the coarse grid")
    centre = points[best]
    fine_axes = {k: (_grid(centre[k], fine[k], n_fine) if fine[k] != 1.0 else np.array([centre[k]]))
                 for k in axes}
    points2 = [dict(zip(fine_axes, vals)) for vals in itertools.product(*fine_axes.values())]
    scores2 = evaluate(build, env, points2, TRAIN_SEEDS)
    best2 = int(np.argmin([s["objective"] for s in scores2]))
    if scores2[best2]["objective"] < scores[best]["objective"]:
        return points2[best2], scores2[best2], len(points) + len(points2)
    return centre, scores[best], len(points) + len(points2)


def pi_stability_scan(model: NominalModel, n: int = 41) -> dict[str, float]:
    """Largest closed-loop |z| of PI depth control on the nominal linear model (servo included,
    zero-order hold at the control period) over an n × n log grid of (k_P, 1/T_I): > 1 means
    unstable. Returns the least unstable point."""
    import control

    A, B = dynamics.state_matrices(model.params, servo=True)
    C = np.zeros((1, A.shape[0]))
    C[0, dynamics.Y] = 1.0
    plant = control.c2d(control.ss(A, B[:, [0]], C, 0.0), model.control_period, "zoh")
    dt = model.control_period
    best = (math.inf, 0.0, 0.0)
    for k_p in np.geomspace(1e-5, 1.0, n):
        for k_i in np.geomspace(1e-6, 1.0, n):
            # k = k_P (y_c − y) + 1/T_I Σ (y_c − y) Δt: rectangle rule like the controller
            pi = control.tf([k_p + k_i * dt, -k_p], [1.0, -1.0], dt)
            radius = float(np.max(np.abs(control.poles(control.feedback(pi * plant, 1)))))
            if radius < best[0]:
                best = (radius, float(k_p), float(k_i))
    return {"grid": f"{n}x{n} log grid, k_p 1e-5..1 rad/m, k_i 1e-6..1 rad/(m s)",
            "least_unstable_pole_radius": best[0], "at_k_p": best[1], "at_k_i": best[2],
            "growth_rate_per_s": math.log(best[0]) / dt}


def provenance(command: str) -> dict[str, str]:
    """The provenance fields every tuned default records (command, date, task, seeds, objective)."""
    return {
        "command": command,
        "date": datetime.date.today().isoformat(),
        "task": "SupercavDepth-v0 defaults (20 ms, 4 s, random start about trim)",
        "train_seeds": f"{TRAIN_SEEDS[0]}..{TRAIN_SEEDS[-1]}",
        "test_seeds": f"{TEST_SEEDS[0]}..{TEST_SEEDS[-1]}",
        "objective": (f"mean RMS depth error (m) on the training seeds; feasible only with no "
                      f"alpha-limit termination and worst |alpha| <= {ALPHA_MARGIN} alpha_S"),
    }


def tune(verbose: bool = True) -> dict[str, Any]:
    """Run the whole search; returns the table that `main` writes to ``gains.json``."""
    t0 = time.perf_counter()
    env = gym.make("SupercavDepth-v0")
    model = NominalModel.from_env(env)
    table: dict[str, Any] = {}
    common = provenance("python -m baselines.tune")

    # --- PID (28) ---------------------------------------------------------------------------
    t = time.perf_counter()
    d = LINEAR_DESIGN
    build_pid = lambda g: PID(model, **g)  # noqa: E731
    axes = {"k_p": d["k_p"] * 2.0 ** np.arange(-2, 9), "t_d": d["t_d"] * 2.0 ** np.arange(-2, 7),
            "k_i": d["k_i"] * 4.0 ** np.arange(-3, 4)}
    pid, pid_train, n_pid = search(build_pid, env, axes,
                                   {"k_p": REFINE, "t_d": REFINE, "k_i": 2.0}, 5)
    pid_test = evaluate(build_pid, env, [pid], TEST_SEEDS)[0]
    table["PID"] = {"gains": pid, "provenance": {
        **common, "search": f"{n_pid} gain sets: 11x9x7 grid, k_p x2^(-2..8), t_d "
        f"x2^(-2..6), k_i x4^(-3..3) of docs/model.md 5's linear design, then 5x5x5 (x{REFINE}, x{REFINE}, x2) about the best",
        "runtime_s": round(time.perf_counter() - t, 1), "train": pid_train, "test": pid_test}}
    if verbose:
        print(f"PID {pid}\n  train {pid_train}\n  test  {pid_test}", flush=True)

    # --- SignSwitchingPID (29), Δk within (30) ----------------------------------------------
    t = time.perf_counter()
    bound = SignSwitchingPID(model, delta_k=1e-3, k_p=1.0, t_d=1.0, k_i=1.0).delta_k_bound
    v = model.params.speed

    def build_relay(g: dict[str, np.ndarray]) -> SignSwitchingPID:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RelayAmplitudeWarning)
            return SignSwitchingPID(model, k_p=np.full_like(g["t_d"], d["k_p"]), **g)

    axes = {"delta_k": np.linspace(0.1, 1.0, 10) * bound,
            "t_d": v * d["t_d"] * 2.0 ** np.arange(-6, 4),
            "k_i": d["k_i"] * 4.0 ** np.arange(-4, 3)}
    relay, relay_train, n_relay = search(build_relay, env, axes,
                                         {"delta_k": 1.1, "t_d": REFINE, "k_i": 2.0}, 5)
    relay = {"delta_k": min(relay["delta_k"], bound), "k_p": d["k_p"], "t_d": relay["t_d"],
             "k_i": relay["k_i"]}
    relay_test = evaluate(lambda g: SignSwitchingPID(model, **g), env, [relay], TEST_SEEDS)[0]
    table["SignSwitchingPID"] = {"gains": relay, "provenance": {
        **common, "search": f"{n_relay} gain sets: delta_k 0.1..1.0 x bound (30) = "
        f"{math.degrees(bound):.4f} deg (10 points), t_d x2^(-6..3) of v*T_D of docs/model.md 5, "
        f"k_i x4^(-4..2) of its 1/T_I; then 5x5x5 (x1.1, x{REFINE}, x2) about the best; k_p fixed at "
        f"{d['k_p']} rad/m (only the direction of the gains matters inside sgn)",
        "delta_k_bound_rad": bound,
        "runtime_s": round(time.perf_counter() - t, 1), "train": relay_train, "test": relay_test}}
    if verbose:
        print(f"SignSwitchingPID {relay}\n  train {relay_train}\n  test  {relay_test}",
              flush=True)

    # --- PI: the negative result -------------------------------------------------------------
    t = time.perf_counter()
    scan = pi_stability_scan(model)
    pi = {"k_p": pid["k_p"], "k_i": pid["k_i"]}
    pi_test = evaluate(lambda g: PID(model, t_d=np.zeros_like(g["k_p"]), **g), env, [pi],
                       TEST_SEEDS)[0]
    table["PI"] = {"gains": pi, "provenance": {
        **common, "search": "not tuned: the tuned PID's k_p and k_i without its derivative "
        "(no PI pair stabilises the loop, Section 3)",
        "linear_stability_scan": scan,
        "runtime_s": round(time.perf_counter() - t, 1), "test": pi_test}}
    if verbose:
        print(f"PI {pi}\n  scan {scan}\n  test (4 s) {pi_test}", flush=True)
    total = time.perf_counter() - t0
    for entry in table.values():
        entry["provenance"]["total_runtime_s"] = round(total, 1)
    # plain floats (the grids are numpy), so the file and a rerun compare equal
    for entry in table.values():
        entry["gains"] = {k: float(v) for k, v in entry["gains"].items()}
    return table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m baselines.tune", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dry-run", action="store_true", help="print, do not write gains.json")
    args = parser.parse_args(argv)
    table = tune()
    print(f"total {table['PID']['provenance']['total_runtime_s']} s")
    if not args.dry_run:
        GAINS_FILE.write_text(json.dumps(table, indent=2) + "\n", encoding="utf-8")
        print(f"wrote {GAINS_FILE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
