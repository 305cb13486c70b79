"""Cost of rendering one SupercavDepth-v0 frame (``render_mode="rgb_array"``).

    python benchmarks/render_cost.py [--frames 500] [--budget-ms 5]

Runs seeded episodes under the tuned PID (`baselines.PID`), calling ``env.render()`` after every
reset and step, and times each ``render()`` call alone (wall clock, ``time.perf_counter``, and
the thread's CPU time, ``time.thread_time``). Prints the median, p99 and max per frame in ms, and
the extra cost per step of the history the env feeds the
renderer (``step`` with ``render_mode="rgb_array"`` against ``render_mode=None``, no ``render``
call). Exits with status 1 if the median exceeds ``--budget-ms`` (default 5 ms). On a shared
machine the p99 carries the other jobs' noise; the median is the figure to compare.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import gymnasium as gym
import numpy as np

import supercav_env  # noqa: F401  (registers the id)
from baselines import PID


def render_times(frames: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(wall-clock, thread CPU) seconds per ``env.render()`` call over ``frames`` frames of PID
    episodes. CPU time leaves out the time other processes hold the core."""
    env = gym.make("SupercavDepth-v0", render_mode="rgb_array")
    ctrl = PID.from_env(env)
    times: list[float] = []
    cpu: list[float] = []
    episode = 0
    while len(times) < frames:
        obs, _ = env.reset(seed=seed + episode)
        episode += 1
        state, start, done = None, True, False
        while not done and len(times) < frames:
            c0, t0 = time.thread_time(), time.perf_counter()
            frame = env.render()
            times.append(time.perf_counter() - t0)
            cpu.append(time.thread_time() - c0)
            assert frame.shape == (400, 600, 3) and frame.dtype == np.uint8
            action, state = ctrl.predict(obs, state=state, episode_start=start)
            start = False
            obs, _, terminated, truncated, _ = env.step(action)
            done = terminated or truncated
    env.close()
    return np.asarray(times), np.asarray(cpu)


def step_time(render_mode: str | None, steps: int, seed: int = 0) -> float:
    """Seconds per ``env.step`` (action 0, resets included) with ``render_mode`` and no render
    call: what feeding the renderer's history costs."""
    env = gym.make("SupercavDepth-v0", render_mode=render_mode)
    action = np.zeros(1, dtype=np.float32)
    env.reset(seed=seed)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    elapsed = time.perf_counter() - t0
    env.close()
    return elapsed / steps


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=500, help="frames timed (default 500)")
    parser.add_argument("--budget-ms", type=float, default=5.0,
                        help="median budget per frame, ms (default 5)")
    args = parser.parse_args(argv)
    if args.frames < 10:
        parser.error(f"--frames must be >= 10, got {args.frames}")
    render_times(20)  # warm-up: imports, caches
    t, cpu = (x * 1e3 for x in render_times(args.frames))
    median, p99 = float(np.median(t)), float(np.percentile(t, 99))
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"render(): {args.frames} frames of 400x600, median {median:.3f} ms, "
          f"p99 {p99:.3f} ms, max {t.max():.3f} ms  (load average {load:.2f} on "
          f"{os.cpu_count()} CPUs)")
    print(f"render() CPU time (thread): median {np.median(cpu):.3f} ms, "
          f"p99 {np.percentile(cpu, 99):.3f} ms")
    with_hist = min(step_time("rgb_array", 2000) for _ in range(3))
    without = min(step_time(None, 2000) for _ in range(3))
    print(f"step(): {without * 1e6:.1f} us without rendering, {with_hist * 1e6:.1f} us with "
          f"render_mode='rgb_array' and no render() call (history feed)")
    ok = median < args.budget_ms
    print(f"{'PASS' if ok else 'FAIL'}: median {median:.3f} ms "
          f"{'<' if ok else '>='} budget {args.budget_ms:g} ms")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
