"""Training and benchmarking of depth controllers on SupercavDepth-v0 (``python -m train``).

    python -m train ppo --timesteps 300000 --seed 0       # also: sac; a run folder in runs/ppo
    python -m train evaluate --policy pid --policy ppo=runs/ppo
    python -m train benchmark                              # every controller, standard suite

In Python::

    import train
    policy = train.load_policy("ppo")                # or "pid", "sac=runs/sac", ...
    result = train.evaluate(policy, episodes=100, seed=0)
    result["rms_depth_error_mean"], result["alpha_limit_rate_mean"]

Modules: `train.config` (rl-zoo3 hyperparameters, env kwargs), `train.training` (SB3 runs),
`train.policies` (`load_policy`), `train.evaluation` (seeded episodes and metrics),
`train.benchmark` (the standard suite, tables, figures: ``train.benchmark.benchmark()``),
`train.privileged` (the ``privileged_critic`` option: a critic that sees each episode's vehicle).
"""

from __future__ import annotations

from .evaluation import (
    METRIC_NAMES,
    Evaluation,
    Trajectories,
    episode_metrics,
    evaluate,
    run_trajectories,
    summarize,
)
from .policies import POLICY_SPECS, SB3Policy, load_policy

__all__ = [
    "METRIC_NAMES", "POLICY_SPECS", "Evaluation", "SB3Policy", "Trajectories", "episode_metrics",
    "evaluate", "load_policy", "run_trajectories", "summarize", "train",
]


def train(*args, **kwargs):  # noqa: ANN002, ANN003 - thin lazy re-export
    """`train.training.train` (imported lazily: torch and SB3 are slow to import)."""
    from .training import train as _train
    return _train(*args, **kwargs)

