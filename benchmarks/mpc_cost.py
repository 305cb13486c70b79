"""Per-step cost of `baselines.LinearMPC` at batch 1, against the control period.

    python benchmarks/mpc_cost.py                  # 3000 steps (15 episodes), default weights
    python benchmarks/mpc_cost.py --steps 5000 --horizon 50
    python benchmarks/mpc_cost.py --robust         # baselines.RobustMPC on randomised episodes

Times each ``predict`` call (wall clock, ``time.perf_counter``: observation decoding, the QP
update, warm start, OSQP solve and the action) over consecutive default episodes
(``SupercavDepth-v0``, seeds 0, 1, ...) at batch 1, after one warm-up episode that also creates
the OSQP workspace. Prints the median, 99th percentile and maximum, each as a fraction of the
control period (20 ms), and OSQP's own iteration counts and solve times. Wall-clock figures
depend on the machine's load (a preempted step counts its wait); the thread's CPU time
(``time.thread_time``) is printed beside them and depends far less on it.
"""

from __future__ import annotations

import argparse
import sys
import time

import gymnasium as gym
import numpy as np

import supercav_env  # noqa: F401  (registers the environment)
from baselines.mpc import LinearMPC


def measure(steps: int, robust: bool = False, **overrides: object) -> dict[str, float]:
    """Run ``steps`` control steps at batch 1; returns per-step costs (s) and OSQP statistics.
    ``robust``: `baselines.RobustMPC` (its filters included) on randomised episodes; its solves
    stopped at the iteration cap (``capped``) move and are counted."""
    if robust:
        from baselines.robust_mpc import RobustMPC
        env = gym.make("SupercavDepth-v0", domain_randomization=True)
        mpc = RobustMPC.from_env(env, **overrides)
    else:
        env = gym.make("SupercavDepth-v0")
        mpc = LinearMPC.from_env(env, **overrides)
    period = env.unwrapped.control_period
    wall, cpu, iters, solve = [], [], [], []
    seed, warmup = 0, True
    while len(wall) < steps:
        obs, _ = env.reset(seed=seed)
        state, start, done = None, True, False
        while not done:
            t, c = time.perf_counter(), time.thread_time()
            action, state = mpc.predict(obs, state=state, episode_start=start)
            dt, dc = time.perf_counter() - t, time.thread_time() - c
            if not warmup:
                wall.append(dt)
                cpu.append(dc)
                iters.append(mpc.last_solve["iterations"])
                solve.append(mpc.last_solve["solve_time"])
            obs, _, terminated, truncated, _ = env.step(action)
            start, done = False, terminated or truncated
        seed, warmup = seed + 1, False
    wall_a, cpu_a = np.array(wall[:steps]), np.array(cpu[:steps])
    return {
        "cpu_median": float(np.median(cpu_a)), "cpu_p99": float(np.percentile(cpu_a, 99)),
        "cpu_max": float(cpu_a.max()),
        "steps": float(wall_a.size), "episodes": float(seed - 1), "control_period": period,
        "median": float(np.median(wall_a)), "p99": float(np.percentile(wall_a, 99)),
        "max": float(wall_a.max()),
        "osqp_iterations_median": float(np.median(iters)),
        "osqp_iterations_p99": float(np.percentile(iters, 99)),
        "osqp_solve_time_median": float(np.median(solve)),
        "osqp_solve_time_p99": float(np.percentile(solve, 99)),
        "fallbacks": float(mpc.fallback_count),
        "capped": float(getattr(mpc, "capped_count", 0)),  # RobustMPC: solves stopped at the cap
        "n_variables": float(mpc.n_variables), "n_constraints": float(mpc.n_constraints),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python benchmarks/mpc_cost.py", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=3000, help="timed steps (default 3000)")
    parser.add_argument("--horizon", type=int, default=None, help="override the horizon N")
    parser.add_argument("--intersample", type=int, default=None,
                        help="override the constrained α points per step")
    parser.add_argument("--robust", action="store_true",
                        help="time baselines.RobustMPC on randomised episodes")
    args = parser.parse_args(argv)
    if args.steps < 100:
        parser.error(f"--steps must be >= 100, got {args.steps}")
    overrides = {k: v for k, v in (("horizon", args.horizon), ("intersample", args.intersample))
                 if v is not None}
    r = measure(args.steps, args.robust, **overrides)
    T = r["control_period"]
    print(f"{'RobustMPC' if args.robust else 'LinearMPC'} per-step cost, batch 1, {int(r['steps'])} steps "
          f"({int(r['episodes'])} episodes after a warm-up one); QP {int(r['n_variables'])} "
          f"variables, {int(r['n_constraints'])} constraints; {int(r['fallbacks'])} fallbacks"
          + (f", {int(r['capped'])} solves stopped at the iteration cap" if args.robust else ""))
    for key in ("median", "p99", "max"):
        print(f"  wall {key:6s} {r[key] * 1e3:8.3f} ms = {r[key] / T:.4f} x control period "
              f"({T * 1e3:g} ms);  CPU {r['cpu_' + key] * 1e3:8.3f} ms = "
              f"{r['cpu_' + key] / T:.4f} x")
    print(f"  OSQP iterations median {r['osqp_iterations_median']:g}, p99 "
          f"{r['osqp_iterations_p99']:g}; OSQP solve time median "
          f"{r['osqp_solve_time_median'] * 1e3:.3f} ms, "
          f"p99 {r['osqp_solve_time_p99'] * 1e3:.3f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
