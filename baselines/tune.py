"""Tune the default gains of the baselines and write ``baselines/gains.json``.

    python -m baselines.tune            # about a minute on 2 cores; --dry-run prints only
    python -m baselines.tune --robust   # RobustPID on the randomised vehicles (baselines.robust)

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
from collections.abc import Callable
from typing import Any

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


def nominal_objective(rms: np.ndarray, n_limit: int, worst: float) -> float:
    """The nominal tuners' objective: mean RMS depth error (m), +inf unless no α-limit ending
    and worst |α| ≤ ALPHA_MARGIN · α_S."""
    return float(np.mean(rms)) if n_limit == 0 and worst <= ALPHA_MARGIN else math.inf


def robust_objective(rms: np.ndarray, n_limit: int, worst: float) -> float:
    """The robust tuners' objective on randomised episodes (`baselines.robust`): mean RMS depth
    error (m) + ALPHA_LIMIT_PENALTY (m) × the fraction of episodes ended at the α-limit. Always
    finite, so a grid where every point loses some episodes still ranks."""
    from .robust import ALPHA_LIMIT_PENALTY
    return float(np.mean(rms)) + ALPHA_LIMIT_PENALTY * n_limit / rms.size


Objective = Callable[[np.ndarray, int, float], float]


def evaluate(build: Callable[[dict[str, np.ndarray]], Any], env: gym.Env,
             points: list[dict[str, float]], seeds: tuple[int, ...],
             objective: Objective = nominal_objective) -> list[dict[str, float]]:
    """Batch summary (`Rollout.summary` plus ``objective``) of every gain set on ``seeds``;
    ``objective(rms per episode, α-limit endings, worst |α|/α_S)`` scores a gain set."""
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
            out.append({
                "objective": objective(rms, n_limit, worst),
                "rms_depth_error_mean": float(np.mean(rms)),
                "rms_depth_error_std": float(np.std(rms)),
                "worst_alpha_ratio": worst,
                "alpha_limit_count": n_limit,
                "final_abs_depth_error_max": float(np.max(m["final_abs_depth_error"][sl])),
                "switches_per_second_mean": float(np.mean(m["switches_per_second"][sl])),
            })
    return out


def search(build: Callable[[dict[str, np.ndarray]], Any], env: gym.Env,
           axes: dict[str, np.ndarray], fine: dict[str, float], n_fine: int,
           seeds: tuple[int, ...] = TRAIN_SEEDS, objective: Objective = nominal_objective,
           constraint: Callable[[list[dict[str, float]]], list[bool]] | None = None,
           history: list[tuple[dict[str, float], dict[str, float]]] | None = None,
           ) -> tuple[dict[str, float], dict[str, float], int]:
    """Coarse grid over ``axes``, then a finer grid of n_fine points per axis about the best
    (neighbouring ratio ``fine[name]``; a ratio of 1 keeps that gain), each gain set on every
    one of ``seeds`` of ``env``. ``constraint(points)`` (optional) marks the feasible points
    before any episode runs; the others score +inf unsimulated. ``history`` (optional) receives
    every (point, summary) simulated. Returns (best gains, their training summary, number of
    gain sets tried)."""
    def run(points: list[dict[str, float]]) -> list[dict[str, float]]:
        ok = [True] * len(points) if constraint is None else list(constraint(points))
        live = [p for p, keep in zip(points, ok) if keep]
        done = iter(evaluate(build, env, live, seeds, objective) if live else [])
        out = [next(done) if keep else {"objective": math.inf, "infeasible": "constraint"}
               for keep in ok]
        if history is not None:
            history.extend((p, r) for p, r, keep in zip(points, out, ok) if keep)
        return out

    points = [dict(zip(axes, vals)) for vals in itertools.product(*axes.values())]
    scores = run(points)
    best = int(np.argmin([s["objective"] for s in scores]))
    if not math.isfinite(scores[best]["objective"]):
        raise RuntimeError("no feasible gain set on the coarse grid")
    centre = points[best]
    fine_axes = {k: (_grid(centre[k], fine[k], n_fine) if fine[k] != 1.0 else np.array([centre[k]]))
                 for k in axes}
    points2 = [dict(zip(fine_axes, vals)) for vals in itertools.product(*fine_axes.values())]
    scores2 = run(points2)
    best2 = int(np.argmin([s["objective"] for s in scores2]))
    if scores2[best2]["objective"] < scores[best]["objective"]:
        return points2[best2], scores2[best2], len(points) + len(points2)
    return centre, scores[best], len(points) + len(points2)


def nominal_constraint(build: Callable[[dict[str, np.ndarray]], Any], reference: float,
                       ratio: float) -> Callable[[list[dict[str, float]]], list[bool]]:
    """An optional nominal requirement of the robust searches (``--nominal-ratio``): on the
    nominal vehicle (``TRAIN_SEEDS``) a gain set must be feasible for the nominal objective (no
    α-limit ending, worst |α| ≤ ALPHA_MARGIN α_S) with a mean RMS at most ``ratio`` ×
    ``reference`` (m, the nominal-tuned counterpart's training value)."""
    env = gym.make("SupercavDepth-v0")

    def check(points: list[dict[str, float]]) -> list[bool]:
        return [r["objective"] <= ratio * reference
                for r in evaluate(build, env, points, TRAIN_SEEDS)]
    return check


def both(first: Callable[[list[dict[str, float]]], list[bool]],
         second: Callable[[list[dict[str, float]]], list[bool]]
         ) -> Callable[[list[dict[str, float]]], list[bool]]:
    """The constraint of `search` that holds where both do (``second`` checked only there)."""
    def check(points: list[dict[str, float]]) -> list[bool]:
        ok = list(first(points))
        live = [p for p, keep in zip(points, ok) if keep]
        rest = iter(second(live) if live else [])
        return [next(rest) if keep else False for keep in ok]
    return check


def nominal_note(counterpart: str, reference: float, ratio: float | None) -> str:
    """The provenance sentence of `nominal_constraint`."""
    if ratio is None:
        return "none"
    return (f"feasible only if, on the nominal vehicle (seeds {TRAIN_SEEDS[0]}..{TRAIN_SEEDS[-1]}"
            f"), no alpha-limit ending, worst |alpha| <= {ALPHA_MARGIN} alpha_S and mean RMS <= "
            f"{ratio} x {reference:.6g} m ({counterpart}'s training value)")


def frontier(history: list[tuple[dict[str, float], dict[str, float]]], most: int = 4
             ) -> list[dict[str, Any]]:
    """The lowest training mean RMS for each count of α-limit endings 0..most, with its point:
    what a robust search trades (how much RMS each ending it refuses costs)."""
    out = []
    for count in range(most + 1):
        rows = [(r["rms_depth_error_mean"], p) for p, r in history
                if r.get("alpha_limit_count") == count]
        if rows:
            rms, point = min(rows, key=lambda t: t[0])
            out.append({"alpha_limit_count": count, "rms_depth_error_mean": rms,
                        "at": {k: float(v) for k, v in point.items()}})
    return out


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
    axes = pid_axes()
    pid, pid_train, n_pid = search(build_pid, env, axes,
                                   {"k_p": REFINE, "t_d": REFINE, "k_i": 2.0}, 5)
    pid_test = evaluate(build_pid, env, [pid], TEST_SEEDS)[0]
    table["PID"] = {"gains": pid, "provenance": {
        **common, "search": f"{n_pid} gain sets: 11x9x7 grid, k_p x2^(-2..8), t_d "
        f"x2^(-2..6), k_i x4^(-3..3) of docs/model.md 5's linear design, then 5x5x5 "
        f"(x{REFINE}, x{REFINE}, x2) about the best",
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


PID_AXES_EXPONENTS = {"k_p": np.arange(-2, 9), "t_d": np.arange(-2, 7), "k_i": np.arange(-3, 4)}
"""Coarse PID grid: LINEAR_DESIGN × 2^(k_p, t_d exponents), × 4^(k_i exponents)."""


ROBUST_PID_EXPONENTS = {"k_p": np.arange(2, 6), "t_d": np.arange(1, 5), "k_i": np.arange(-1, 2)}
"""Coarse grid of the robust PID, the part of ``PID_AXES_EXPONENTS`` about the nominal optimum
(k_p 2^4.6, t_d 2^2, k_i 4^0 of LINEAR_DESIGN) and towards the gentler side. Smaller than the
nominal grid because a randomised episode costs about 40 times a nominal one (the vector env
steps randomised vehicles one by one)."""
CORNER_NOTE = ("feasible only if the unsaturated linear law keeps the sampled closed loop stable "
               "(spectral radius < 1) on the nominal vehicle and at all 2^11 corners of the "
               "randomisation box, with and without the one-step observation delay")
"""The provenance sentence of `baselines.robust.corner_constraint`."""
ROBUST_N_FINE = 3
"""Points per axis of the robust searches' second grid."""


def pid_axes(exponents: dict[str, np.ndarray] | None = None) -> dict[str, np.ndarray]:
    """The coarse PID grid: LINEAR_DESIGN × 2^(k_p, t_d exponents), × 4^(k_i exponents)
    (default ``PID_AXES_EXPONENTS``)."""
    d, e = LINEAR_DESIGN, (PID_AXES_EXPONENTS if exponents is None else exponents)
    axes = {"k_p": d["k_p"] * 2.0 ** e["k_p"], "t_d": d["t_d"] * 2.0 ** e["t_d"],
            "k_i": d["k_i"] * 4.0 ** e["k_i"]}
    return axes


def tune_robust(verbose: bool = True, axes: dict[str, np.ndarray] | None = None,
                n_fine: int = ROBUST_N_FINE, seeds: tuple[int, ...] | None = None,
                nominal_ratio: float | None = None) -> dict[str, Any]:
    """`RobustPID`: the PID's search on the randomised vehicles with the robust objective
    (`baselines.robust`); ``nominal_ratio`` adds `nominal_constraint` at that ratio. Returns
    {"pid_robust": entry}."""
    from .robust import ROBUST_CHECK_SEEDS, ROBUST_ENV_KWARGS, ROBUST_TRAIN_SEEDS, robust_provenance

    t = time.perf_counter()
    seeds = ROBUST_TRAIN_SEEDS if seeds is None else tuple(seeds)
    env = gym.make("SupercavDepth-v0", **ROBUST_ENV_KWARGS)
    nominal_env = gym.make("SupercavDepth-v0")
    model = NominalModel.from_env(env)
    build = lambda g: PID(model, **g)  # noqa: E731
    axes = pid_axes(ROBUST_PID_EXPONENTS) if axes is None else axes
    from .gains import load_gains_file
    reference = float(load_gains_file()["PID"]["provenance"]["train"]["rms_depth_error_mean"])
    history: list[tuple[dict[str, float], dict[str, float]]] = []
    from .robust import corner_constraint, pid_linear
    constraint = corner_constraint(pid_linear, lambda g: PID(model, **g), model.params)
    if nominal_ratio is not None:
        constraint = both(constraint, nominal_constraint(build, reference, nominal_ratio))
    pid, train, n = search(build, env, axes, {"k_p": REFINE, "t_d": REFINE, "k_i": 2.0}, n_fine,
                           seeds, robust_objective, constraint, history)
    pid = {k: float(v) for k, v in pid.items()}
    check = evaluate(build, env, [pid], ROBUST_CHECK_SEEDS, robust_objective)[0]
    nominal = evaluate(build, nominal_env, [pid], TEST_SEEDS)[0]
    entry = {"gains": pid, "provenance": {
        **robust_provenance("python -m baselines.tune --robust"),
        "search": f"{n} gain sets: {'x'.join(str(len(v)) for v in axes.values())} grid "
                  f"k_p {[round(float(x), 6) for x in axes['k_p']]}, t_d "
                  f"{[round(float(x), 6) for x in axes['t_d']]}, k_i "
                  f"{[round(float(x), 8) for x in axes['k_i']]} (ROBUST_PID_EXPONENTS of "
                  f"model.md 5's linear design), then {n_fine}x{n_fine}x{n_fine} "
                  f"(x{REFINE}, x{REFINE}, x2) about "
                  f"the best",
        "train_seeds_used": f"{seeds[0]}..{seeds[-1]} ({len(seeds)} randomised)",
        "corner_constraint": CORNER_NOTE,
        "nominal_constraint": nominal_note("PID", reference, nominal_ratio),
        "frontier": frontier(history),
        "runtime_s": round(time.perf_counter() - t, 1), "train": train,
        "test_randomised": check, "test_nominal": nominal}}
    if verbose:
        print(f"pid_robust {pid}\n  train {train}\n  randomised test {check}\n"
              f"  nominal test {nominal}", flush=True)
    return {"pid_robust": entry}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m baselines.tune", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dry-run", action="store_true", help="print, do not write gains.json")
    parser.add_argument("--robust", action="store_true",
                        help="tune pid_robust on the randomised vehicles (baselines.robust) and "
                             "write its entry of robust_gains.json")
    parser.add_argument("--nominal-ratio", type=float, default=None,
                        help="with --robust: only gain sets within this factor of the nominal "
                             "PID's nominal training RMS (an experiment; off by default)")
    args = parser.parse_args(argv)
    if args.robust:
        from .robust import write_entries
        entries = tune_robust(nominal_ratio=args.nominal_ratio)
        if not args.dry_run:
            write_entries(entries)
            print("wrote pid_robust to robust_gains.json")
        return 0
    table = tune()
    print(f"total {table['PID']['provenance']['total_runtime_s']} s")
    if not args.dry_run:
        GAINS_FILE.write_text(json.dumps(table, indent=2) + "\n", encoding="utf-8")
        print(f"wrote {GAINS_FILE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
