"""Golden trajectories of the baselines: one seeded closed-loop episode per controller.

    python -m baselines.golden                 # rewrite tests/golden/<Controller>.json
    python -m baselines.golden --check         # compare only, exit 1 on a mismatch

Each file holds the configuration (env id, seed, gains) and, at every control instant of one
episode of the default ``SupercavDepth-v0``, the depth (m) and α (rad), and the action of every
step: about 600 numbers. ``tests/test_baselines.py`` reruns the episode and compares with
rtol 1e-9 / atol 1e-12 (`RTOL`, `ATOL`): not bitwise, so a faster code path that differs in the
last bits still passes, but any change of the dynamics, the task or a controller fails.
Regenerate only after such a change was intended, and say so in the commit.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from supercav_env import ENV_ID

from .controllers import PI, PID, Controller, SignSwitchingPID, TrimHold
from .rollout import run_episodes

SEED = 7
CONTROLLERS: dict[str, type[Controller]] = {
    cls.__name__: cls for cls in (SignSwitchingPID, PID, PI, TrimHold)}
"""The controllers with a golden file, by class name (the file's name)."""
GOLDEN_DIR = Path(__file__).resolve().parents[1] / "tests" / "golden"
RTOL = 1e-9
ATOL = 1e-12


def record(name: str) -> dict[str, Any]:
    """The golden record of controller ``name``: config and trajectories (JSON-ready)."""
    env = gym.make(ENV_ID)
    ctrl = CONTROLLERS[name].from_env(env)
    r = run_episodes(ctrl, [SEED], lambda: gym.make(ENV_ID))
    n = int(r.length[0])
    depth = r.depth_error[: n + 1, 0] + env.unwrapped.target_depth
    return {
        "env_id": ENV_ID,
        "seed": SEED,
        "controller": name,
        "gains": CONTROLLERS[name].default_gains(),
        "steps": n,
        "termination": r.termination[0],
        "depth": [float(x) for x in depth],
        "alpha": [float(x) for x in r.alpha[: n + 1, 0]],
        "action": [float(x) for x in r.action[:n, 0]],
    }


def compare(name: str, golden: dict[str, Any]) -> list[str]:
    """Differences between a fresh run and ``golden`` (empty when they agree)."""
    fresh = record(name)
    problems = []
    for key in ("env_id", "seed", "gains", "steps", "termination"):
        if fresh[key] != golden[key]:
            problems.append(f"{name}: {key} {fresh[key]!r} != golden {golden[key]!r}")
    if problems:
        return problems
    for key in ("depth", "alpha", "action"):
        a, b = np.asarray(fresh[key]), np.asarray(golden[key])
        if not np.allclose(a, b, rtol=RTOL, atol=ATOL):
            i = int(np.argmax(~np.isclose(a, b, rtol=RTOL, atol=ATOL)))
            problems.append(f"{name}: {key}[{i}] = {a[i]!r}, golden {b[i]!r} (first mismatch)")
    return problems


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m baselines.golden", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true", help="compare, do not write")
    parser.add_argument("--dir", type=Path, default=GOLDEN_DIR, help="golden directory")
    args = parser.parse_args(argv)
    failed = False
    for name in CONTROLLERS:
        path = args.dir / f"{name}.json"
        if args.check:
            problems = compare(name, json.loads(path.read_text(encoding="utf-8")))
            for p in problems:
                print(p)
            failed |= bool(problems)
        else:
            args.dir.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(record(name), indent=1) + "\n", encoding="utf-8")
            print(f"wrote {path}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
