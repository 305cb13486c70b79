"""SupercavDepth-v0 under RLlib: PPO (RLlib's new API stack) for a few iterations, then the
trained module through the project's benchmark metrics (`train.evaluate`).

    pip install -e '.[rllib]'        # ray[rllib]; it pins its own gymnasium (2.61.0: ==1.2.2)
    python examples/rllib_ppo.py                      # 2 iterations of 1000 steps, ~1 min
    python examples/rllib_ppo.py --iterations 200 --env-kwargs domain_randomization=true

The environment is registered with `ray.tune.register_env` under ``ENV_NAME``; its creator
imports ``supercav_env`` (so every RLlib env runner, on any node, registers the id) and calls
``gym.make("SupercavDepth-v0", **config)`` with the ``env_config`` given to
``PPOConfig.environment`` (plain data as for ``--env-kwargs`` of ``python -m train``: dataclass
fields such as ``reward_weights`` as dicts). The hyperparameters are RLlib's defaults apart from
the batch sizes; they are not tuned for this task (the tuned PPO is stable-baselines3's,
``python -m train ppo``).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from typing import Any

ENV_ID = "SupercavDepth-v0"
ENV_NAME = "supercav_depth"
"""The name the environment is registered under with `ray.tune.register_env`."""


def env_creator(config: dict[str, Any]) -> Any:
    """RLlib's env creator: ``gym.make("SupercavDepth-v0", **config)``."""
    import gymnasium as gym

    import supercav_env  # noqa: F401  (registers SupercavDepth-v0 in this process)
    from train.config import build_env_kwargs
    return gym.make(ENV_ID, **build_env_kwargs(dict(config or {})))


def register() -> str:
    """Register the environment with Ray Tune (RLlib looks it up there); returns its name."""
    from ray.tune.registry import register_env
    register_env(ENV_NAME, env_creator)
    return ENV_NAME


def build_config(env_config: dict[str, Any] | None = None, batch: int = 1000, seed: int = 0
                 ) -> Any:
    """A small single-process PPOConfig: no remote env runners, no remote learners."""
    from ray.rllib.algorithms.ppo import PPOConfig
    return (
        PPOConfig()
        .environment(register(), env_config=dict(env_config or {}))
        .env_runners(num_env_runners=0, num_envs_per_env_runner=1)
        .learners(num_learners=0)
        .training(train_batch_size_per_learner=batch, minibatch_size=min(250, batch),
                  num_epochs=4, lr=3e-4, gamma=0.99)
        .debugging(seed=seed)
    )


class RLlibPolicy:
    """An RLlib RLModule behind the stable-baselines3 ``predict`` contract (deterministic: the
    mean of the Gaussian), so `train.evaluate` can score it like any other controller."""

    def __init__(self, module: Any, name: str = "rllib_ppo") -> None:
        self.module = module
        self.name = name

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[Any, Any]:
        import numpy as np
        import torch
        from ray.rllib.core.columns import Columns

        obs = np.asarray(observation, dtype=np.float32)
        batch = obs[None] if obs.ndim == 1 else obs
        with torch.no_grad():
            out = self.module.forward_inference({Columns.OBS: torch.from_numpy(batch)})
        inputs = out[Columns.ACTION_DIST_INPUTS].numpy()
        n_act = inputs.shape[-1] // 2  # DiagGaussian: [mean, log_std]
        action = np.clip(inputs[..., :n_act], -1.0, 1.0).astype(np.float32)
        return (action[0] if obs.ndim == 1 else action), None


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python examples/rllib_ppo.py", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--iterations", type=int, default=2,
                        help="RLlib training iterations (default 2)")
    parser.add_argument("--batch", type=int, default=1000,
                        help="env steps per iteration (default 1000)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--env-kwargs", nargs="*", default=[], metavar="K=V",
                        help="gym.make kwargs, e.g. domain_randomization=true "
                             "reward_weights.alpha_margin=0.8")
    parser.add_argument("--eval-episodes", type=int, default=10,
                        help="benchmark episodes of the trained module (seeds 0..; 0: none)")
    parser.add_argument("--num-cpus", type=int, default=1, help="CPUs of the local Ray instance")
    args = parser.parse_args(argv)
    for name in ("iterations", "batch", "num_cpus"):
        if getattr(args, name) < 1:
            parser.error(f"--{name.replace('_', '-')} must be >= 1, got {getattr(args, name)}")
    if args.eval_episodes < 0:
        parser.error(f"--eval-episodes must be >= 0, got {args.eval_episodes}")

    try:
        import ray
        from ray.rllib.algorithms.ppo import PPOConfig  # noqa: F401
    except ImportError as exc:
        parser.exit(2, f"{parser.prog}: error: needs RLlib ({exc}); install it with "
                       f"pip install 'supercav-env[rllib]'\n")
    from train.config import parse_env_kwargs
    env_config = parse_env_kwargs(args.env_kwargs)

    ray.init(num_cpus=args.num_cpus, include_dashboard=False)
    try:
        algo = build_config(env_config, args.batch, args.seed).build_algo()
        start = time.perf_counter()
        for i in range(1, args.iterations + 1):
            result = algo.train()
            runners = result.get("env_runners", {})
            print(f"iteration {i}: env steps {runners.get('num_env_steps_sampled_lifetime')}, "
                  f"episode return mean {runners.get('episode_return_mean')}, "
                  f"episodes {runners.get('num_episodes_lifetime')}", flush=True)
        print(f"trained {args.iterations} iterations in {time.perf_counter() - start:.1f} s")
        if args.eval_episodes:
            from train.config import build_env_kwargs
            from train.evaluation import evaluate
            policy = RLlibPolicy(algo.get_module())
            summary = evaluate(policy, args.eval_episodes, 0, build_env_kwargs(env_config)).summary
            print(f"benchmark metrics over {args.eval_episodes} episodes (seeds 0..): "
                  f"RMS depth error {summary['rms_depth_error_mean']:.4f} m, α-limit rate "
                  f"{summary['alpha_limit_rate_mean']:.2f}, return {summary['mean_return_mean']:.1f}")
        algo.stop()
    finally:
        ray.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
