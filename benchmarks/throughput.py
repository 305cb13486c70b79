"""Throughput of SupercavDepth-v0 against Gymnasium's own CartPole and Pendulum, in one run.

    python benchmarks/throughput.py [--seconds 2] [--sizes 64 1024 8192] [--ppo-steps 8192]

Measures, side by side on this machine:
1. steps/s of ``gym.make("SupercavDepth-v0")`` vs ``gym.make("CartPole-v1")`` and
   ``gym.make("Pendulum-v1")`` (random actions, resets included);
2. env-steps/s of the native vector env vs ``gym.make_vec("CartPole-v1",
   vectorization_mode="vector_entry_point")`` at each N (random actions, autoresets included);
3. PPO training env-steps/s with the native vector env (through ``train.vecenv``) vs
   ``DummyVecEnv`` of single envs at the same n_envs;
4. peak memory of the vector env at the largest N (tracemalloc, numpy allocations).

Prints each figure and its ratio. Timings are best-of-three of ``--seconds`` each, to damp the
noise of a shared machine.
"""

from __future__ import annotations

import argparse
import time
import tracemalloc
from collections.abc import Callable

import gymnasium as gym

import supercav_env  # noqa: F401  (registers the id)


def best_rate(run: Callable[[int], int], seconds: float, repeats: int = 3) -> float:
    """Best of ``repeats`` rates (items/s) of ``run(n)``, each about ``seconds`` long."""
    n = 16
    while True:  # calibrate
        t0 = time.perf_counter()
        run(n)
        if time.perf_counter() - t0 > 0.05:
            break
        n *= 4
    t0 = time.perf_counter()
    run(n)
    per = (time.perf_counter() - t0) / n
    n = max(1, int(seconds / per))
    best = 0.0
    for _ in range(repeats):
        t0 = time.perf_counter()
        items = run(n)
        best = max(best, items / (time.perf_counter() - t0))
    return best


def single_env_rate(env_id: str, seconds: float) -> float:
    env = gym.make(env_id)
    env.reset(seed=0)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(1024)]

    def run(n: int) -> int:
        for i in range(n):
            _, _, terminated, truncated, _ = env.step(actions[i % 1024])
            if terminated or truncated:
                env.reset()
        return n

    return best_rate(run, seconds)


def vector_env_rate(env_id: str, num_envs: int, seconds: float) -> float:
    envs = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point")
    envs.reset(seed=0)
    envs.action_space.seed(0)
    actions = [envs.action_space.sample() for _ in range(16)]

    def run(n: int) -> int:
        for i in range(n):
            envs.step(actions[i % 16])
        return n * num_envs

    return best_rate(run, seconds)


def ppo_rate(native: bool, n_envs: int, steps: int) -> float:
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor

    from supercav_env import SupercavDepthEnv
    from train.vecenv import GymnasiumVecEnvAdapter

    if native:
        venv = VecMonitor(GymnasiumVecEnvAdapter(gym.make_vec("SupercavDepth-v0",
                                                              num_envs=n_envs)))
    else:
        venv = VecMonitor(DummyVecEnv([SupercavDepthEnv for _ in range(n_envs)]))
    model = PPO("MlpPolicy", venv, n_steps=max(1, 2048 // n_envs), batch_size=256, n_epochs=1,
                seed=0, device="cpu", verbose=0)
    model.learn(steps // 4)  # warm-up
    before, t0 = model.num_timesteps, time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)  # whole rollouts: at least ``steps``
    return (model.num_timesteps - before) / (time.perf_counter() - t0)


def peak_memory(num_envs: int, steps: int = 50) -> float:
    """Peak traced memory (MiB) of building, resetting and stepping the vector env."""
    tracemalloc.start()
    envs = gym.make_vec("SupercavDepth-v0", num_envs=num_envs)
    envs.reset(seed=0)
    a = envs.action_space.sample()
    for _ in range(steps):
        envs.step(a)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak / 2**20


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=2.0, help="per timing (default 2)")
    parser.add_argument("--sizes", type=int, nargs="+", default=[64, 1024, 8192])
    parser.add_argument("--ppo-envs", type=int, default=8, help="n_envs of the PPO timing")
    parser.add_argument("--ppo-steps", type=int, default=16384, help="PPO timesteps timed")
    args = parser.parse_args(argv)
    if not args.seconds > 0:
        parser.error(f"--seconds must be > 0, got {args.seconds}")
    for name, values in (("--sizes", args.sizes), ("--ppo-envs", [args.ppo_envs])):
        if min(values) < 1:
            parser.error(f"{name} must be >= 1, got {min(values)}")
    if args.ppo_steps < 1:
        parser.error(f"--ppo-steps must be >= 1, got {args.ppo_steps}")

    print("## single environment, steps/s (gym.make, random actions)")
    ours = single_env_rate("SupercavDepth-v0", args.seconds)
    for ref in ("CartPole-v1", "Pendulum-v1"):
        theirs = single_env_rate(ref, args.seconds)
        print(f"SupercavDepth-v0 {ours:12,.0f}   {ref:12s} {theirs:12,.0f}   ratio {ours / theirs:5.2f}")

    print("\n## vector environment, env-steps/s (vector_entry_point, random actions)")
    for n in args.sizes:
        ours = vector_env_rate("SupercavDepth-v0", n, args.seconds)
        theirs = vector_env_rate("CartPole-v1", n, args.seconds)
        print(f"N = {n:5d}: SupercavDepthVectorEnv {ours:14,.0f}   CartPoleVectorEnv "
              f"{theirs:14,.0f}   ratio {ours / theirs:5.2f}")

    print(f"\n## PPO training, env-steps/s (n_envs = {args.ppo_envs}, MlpPolicy, CPU)")
    native = ppo_rate(True, args.ppo_envs, args.ppo_steps)
    dummy = ppo_rate(False, args.ppo_envs, args.ppo_steps)
    print(f"native vector env {native:10,.0f}   DummyVecEnv {dummy:10,.0f}   ratio "
          f"{native / dummy:5.2f}")

    n = max(args.sizes)
    print(f"\n## peak memory of the vector env at N = {n}: {peak_memory(n):.1f} MiB (tracemalloc)")


if __name__ == "__main__":
    main()
