"""Choose the default weights of `LQI` and `LinearMPC`; write ``baselines/optimal_weights.json``.

    python -m baselines.tune_optimal            # a few minutes on 2 cores; --dry-run prints only
    python -m baselines.tune_optimal --robust   # RobustLQI on the randomised vehicles

Method: that of `baselines.tune` (same task, same seeds, same objective, same two-stage grid,
its `evaluate` and `search`), on the three Bryson scales of `baselines.lqi.lq_weights`:

* Task: the default ``SupercavDepth-v0`` (20 ms, 4 s, random start about trim).
* Training seeds ``baselines.tune.TRAIN_SEEDS`` (1000..1063) choose; held-out
  ``baselines.tune.TEST_SEEDS`` (2000..2099, disjoint) report. The tests use seeds 0..99.
* Objective: mean RMS depth error (m) on the training seeds; feasible only with no α-limit
  termination and worst |α| (1 ms samples) ≤ ALPHA_MARGIN · α_S on every training episode.
* `LQI`: a 6 × 6 × 5 log grid (depth_scale 0.025..0.8 m, alpha_scale 0.5..16 mrad,
  integral_scale 0.01..1 m·s), then 5 × 5 × 5 (× 1.25 each) about the best.
* `LinearMPC`: its own constraint |α| ≤ 0.89 α_S lets weights run that would push the
  unconstrained LQI past α_S, so it is searched again, smaller (a QP per step and episode):
  alpha_scale × 2^(0..4) of the LQI's, depth_scale × 2^(−2..0) of the LQI's (more aggressive
  only: the constraint is what lets it go further), integral_scale fixed at the LQI's; then
  3 × 3 (× 1.25) about the best. Horizon, margin and inter-sample points stay at `MPC_DEFAULTS`.
"""

from __future__ import annotations

import argparse
import functools
import json
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import supercav_env  # noqa: F401  (registers the environment)

from .controllers import NominalModel
from .tune import TEST_SEEDS, TRAIN_SEEDS, evaluate, provenance, search

WEIGHTS_FILE = Path(__file__).with_name("optimal_weights.json")
LQI_AXES = {
    "depth_scale": 0.025 * 2.0 ** np.arange(6),
    "alpha_scale": 5e-4 * 2.0 ** np.arange(6),
    "integral_scale": np.array([0.01, 0.03, 0.1, 0.3, 1.0]),
}
LQI_REFINE = 1.25
"""Ratio between neighbouring points of the second LQI grid (5 points per axis)."""


@functools.lru_cache(maxsize=1)
def load_weights_file() -> dict[str, Any]:
    """The parsed ``optimal_weights.json``: {controller: {"gains": {...}, "provenance": {...}}}."""
    try:
        text = WEIGHTS_FILE.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FileNotFoundError(
            f"{WEIGHTS_FILE} is missing; regenerate it with `python -m baselines.tune_optimal`"
        ) from None
    return json.loads(text)


def default_weights(controller: str) -> dict[str, Any]:
    """The default keyword arguments of ``controller`` ("LQI" or "LinearMPC")."""
    table = load_weights_file()
    if controller not in table:
        raise KeyError(f"{WEIGHTS_FILE} has no entry {controller!r}; it holds {sorted(table)}")
    return dict(table[controller]["gains"])


class Stacked:
    """Controllers side by side on column blocks of one batch: column j is run by
    ``controllers[j // block]`` (the layout of `baselines.rollout.simulate` with ``repeat``)."""

    def __init__(self, controllers: list[Any], block: int) -> None:
        self.controllers, self.block = controllers, block

    def predict(self, observation: np.ndarray, state: np.ndarray | None = None,
                episode_start: np.ndarray | None = None, deterministic: bool = True
                ) -> tuple[np.ndarray, np.ndarray]:
        """The SB3 contract on a (N, 7) batch, N = len(controllers) · block."""
        n = observation.shape[0]
        actions = np.empty((n, 1), dtype=np.float32)
        pieces = []
        for i, ctrl in enumerate(self.controllers):
            sl = slice(i * self.block, (i + 1) * self.block)
            a, s = ctrl.predict(observation[sl], None if state is None else state[sl],
                                None if episode_start is None else episode_start[sl])
            actions[sl] = a
            pieces.append(np.asarray(s, dtype=float))
        # each controller's state stacked along the batch ((N,) integrators, (N, n) H∞ states)
        return actions, np.concatenate(pieces, axis=0)


def _builder(cls: type, model: NominalModel, block: int, fixed: dict[str, Any] | None = None
             ) -> Any:
    """A ``build(gains)`` for `baselines.tune.evaluate` on ``block`` seeds: the gains are arrays
    with each gain set repeated ``block`` times."""
    def build(gains: dict[str, np.ndarray]) -> Stacked:
        n = len(next(iter(gains.values())))
        if n % block:
            raise ValueError(f"gain arrays of length {n} are not whole blocks of seeds")
        sets = [{k: float(v[i]) for k, v in gains.items()} for i in range(0, n, block)]
        return Stacked([cls(model, **s, **(fixed or {})) for s in sets], block)
    return build


def tune(verbose: bool = True) -> dict[str, Any]:
    """Run both searches; returns the table that `main` writes to ``optimal_weights.json``."""
    from .lqi import LQI
    from .mpc import MPC_DEFAULTS, LinearMPC

    t0 = time.perf_counter()
    env = gym.make("SupercavDepth-v0")
    model = NominalModel.from_env(env)
    common = provenance("python -m baselines.tune_optimal")
    table: dict[str, Any] = {}

    t = time.perf_counter()
    lqi, lqi_train, n_lqi = search(_builder(LQI, model, len(TRAIN_SEEDS)), env, LQI_AXES,
                                   dict.fromkeys(LQI_AXES, LQI_REFINE), 5)
    lqi_test = evaluate(_builder(LQI, model, len(TEST_SEEDS)), env, [lqi], TEST_SEEDS)[0]
    table["LQI"] = {"gains": {k: float(v) for k, v in lqi.items()}, "provenance": {
        **common, "search": f"{n_lqi} weight sets: 6x6x5 grid depth_scale 0.025*2^(0..5) m, "
        f"alpha_scale 5e-4*2^(0..5) rad, integral_scale (0.01, 0.03, 0.1, 0.3, 1) m s; then "
        f"5x5x5 (x{LQI_REFINE} each) about the best",
        "runtime_s": round(time.perf_counter() - t, 1), "train": lqi_train, "test": lqi_test}}
    if verbose:
        print(f"LQI {lqi}\n  train {lqi_train}\n  test  {lqi_test}", flush=True)

    t = time.perf_counter()
    fixed = dict(MPC_DEFAULTS)
    train_fixed = {**fixed, "integral_scale": lqi["integral_scale"]}
    build = _builder(LinearMPC, model, len(TRAIN_SEEDS), train_fixed)
    axes = {"depth_scale": lqi["depth_scale"] * 2.0 ** np.arange(-2, 1),
            "alpha_scale": lqi["alpha_scale"] * 2.0 ** np.arange(0, 5)}
    mpc, mpc_train, n_mpc = search(build, env, axes, dict.fromkeys(axes, 1.25), 3)
    mpc = {**{k: float(v) for k, v in mpc.items()}, "integral_scale": lqi["integral_scale"],
           **fixed}
    mpc_test = evaluate(_builder(LinearMPC, model, len(TEST_SEEDS), train_fixed), env,
                        [{k: mpc[k] for k in axes}], TEST_SEEDS)[0]
    table["LinearMPC"] = {"gains": mpc, "provenance": {
        **common, "search": f"{n_mpc} weight sets: depth_scale x2^(-2..0) and alpha_scale "
        f"x2^(0..4) of the LQI's, integral_scale the LQI's; then 3x3 (x1.25) about the best; "
        f"horizon, margin and inter-sample constraints fixed (MPC_DEFAULTS)",
        "runtime_s": round(time.perf_counter() - t, 1), "train": mpc_train, "test": mpc_test}}
    if verbose:
        print(f"LinearMPC {mpc}\n  train {mpc_train}\n  test  {mpc_test}", flush=True)
    total = time.perf_counter() - t0
    for entry in table.values():
        entry["provenance"]["total_runtime_s"] = round(total, 1)
    return table


ROBUST_LQI_AXES = {
    "depth_scale": 0.2 * 2.0 ** np.arange(0, 4),
    "alpha_scale": 0.016 * 2.0 ** np.arange(0, 4),
    "integral_scale": np.array([0.3, 1.25, 5.0]),
}
"""Coarse grid of the robust LQI: from the nominal optimum (0.2 m, 16 mrad, 1.25 m·s) towards
gentler depth loops and a lighter α weight, 4 × 4 × 3 (a randomised episode costs about 40
nominal ones, so the grid is smaller than ``LQI_AXES``). Lighter, not heavier, on α: with the
one-step observation delay a stiff α loop diverges at corners of the box (the nominal weights:
spectral radius 1.061 per step; alpha_scale ≥ 0.064 rad keeps every corner stable)."""


def tune_robust(verbose: bool = True, axes: dict[str, np.ndarray] | None = None,
                n_fine: int | None = None, seeds: tuple[int, ...] | None = None,
                nominal_ratio: float | None = None) -> dict[str, Any]:
    """`RobustLQI`: the LQI's search on the randomised vehicles with the robust objective
    (`baselines.robust`); ``nominal_ratio`` adds `baselines.tune.nominal_constraint`. Returns
    {"lqi_robust": entry}."""
    from .lqi import LQI
    from .robust import ROBUST_CHECK_SEEDS, ROBUST_ENV_KWARGS, ROBUST_TRAIN_SEEDS, robust_provenance
    from .tune import (
        CORNER_NOTE,
        ROBUST_N_FINE,
        both,
        frontier,
        nominal_constraint,
        nominal_note,
        robust_objective,
    )

    t = time.perf_counter()
    seeds = ROBUST_TRAIN_SEEDS if seeds is None else tuple(seeds)
    n_fine = ROBUST_N_FINE if n_fine is None else n_fine
    axes = ROBUST_LQI_AXES if axes is None else axes
    env = gym.make("SupercavDepth-v0", **ROBUST_ENV_KWARGS)
    model = NominalModel.from_env(env)
    reference = float(load_weights_file()["LQI"]["provenance"]["train"]["rms_depth_error_mean"])
    history: list[Any] = []
    from .robust import corner_constraint, lqi_linear
    constraint = corner_constraint(lqi_linear, lambda g: LQI(model, **g), model.params)
    if nominal_ratio is not None:
        constraint = both(constraint, nominal_constraint(
            _builder(LQI, model, len(TRAIN_SEEDS)), reference, nominal_ratio))
    lqi, train, n = search(_builder(LQI, model, len(seeds)), env, axes,
                           dict.fromkeys(axes, LQI_REFINE), n_fine, seeds, robust_objective,
                           constraint, history)
    lqi = {k: float(v) for k, v in lqi.items()}
    check = evaluate(_builder(LQI, model, len(ROBUST_CHECK_SEEDS)), env, [lqi],
                     ROBUST_CHECK_SEEDS, robust_objective)[0]
    nominal = evaluate(_builder(LQI, model, len(TEST_SEEDS)), gym.make("SupercavDepth-v0"),
                       [lqi], TEST_SEEDS)[0]
    entry = {"gains": lqi, "provenance": {
        **robust_provenance("python -m baselines.tune_optimal --robust"),
        "search": f"{n} weight sets: {'x'.join(str(len(v)) for v in axes.values())} grid "
                  + ", ".join(f"{k} {[round(float(x), 6) for x in v]}" for k, v in axes.items())
                  + f"; then {n_fine} per axis (x{LQI_REFINE} each) about the best",
        "train_seeds_used": f"{seeds[0]}..{seeds[-1]} ({len(seeds)} randomised)",
        "corner_constraint": CORNER_NOTE,
        "nominal_constraint": nominal_note("LQI", reference, nominal_ratio),
        "frontier": frontier(history),
        "runtime_s": round(time.perf_counter() - t, 1), "train": train,
        "test_randomised": check, "test_nominal": nominal}}
    if verbose:
        print(f"lqi_robust {lqi}\n  train {train}\n  randomised test {check}\n"
              f"  nominal test {nominal}", flush=True)
    return {"lqi_robust": entry}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m baselines.tune_optimal", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dry-run", action="store_true",
                        help="print, do not write optimal_weights.json")
    parser.add_argument("--robust", action="store_true",
                        help="tune lqi_robust on the randomised vehicles (baselines.robust) and "
                             "write its entry of robust_gains.json")
    parser.add_argument("--nominal-ratio", type=float, default=None,
                        help="with --robust: only weight sets within this factor of the "
                             "nominal LQI's nominal training RMS (an experiment; off by default)")
    args = parser.parse_args(argv)
    if args.robust:
        from .robust import write_entries
        entries = tune_robust(nominal_ratio=args.nominal_ratio)
        if not args.dry_run:
            write_entries(entries)
            print(f"wrote {sorted(entries)} to robust_gains.json")
        return 0
    table = tune()
    if not args.dry_run:
        WEIGHTS_FILE.write_text(json.dumps(table, indent=2) + "\n", encoding="utf-8")
        print(f"wrote {WEIGHTS_FILE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
