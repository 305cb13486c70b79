"""Tianshou: the single env and its vector envs (DummyVectorEnv, SubprocVectorEnv) of single
envs, its Collector for a few hundred steps with an untrained PPO policy, then one PPO update
on what it collected (Tianshou compiles its numba kernels at first use: about 30 s). Tianshou
builds its own vector envs from env factories; it does not wrap a Gymnasium VectorEnv such as
gym.make_vec's."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
import torch

pytest.importorskip("tianshou")
from tianshou import env as tianshou_env
from tianshou.algorithm import PPO
from tianshou.algorithm.algorithm_base import policy_within_training_step
from tianshou.algorithm.modelfree.reinforce import ProbabilisticActorPolicy
from tianshou.algorithm.optim import AdamOptimizerFactory
from tianshou.data import Collector, VectorReplayBuffer
from tianshou.utils.net.common import Net
from tianshou.utils.net.continuous import ContinuousActorProbabilistic, ContinuousCritic

pytestmark = pytest.mark.compat

N_ENVS, N_STEPS = 2, 400


def _gaussian(loc_scale):
    loc, scale = loc_scale
    return torch.distributions.Independent(torch.distributions.Normal(loc, scale), 1)


def _ppo(env: gym.Env) -> PPO:
    obs_shape, act_shape = env.observation_space.shape, env.action_space.shape
    actor = ContinuousActorProbabilistic(
        preprocess_net=Net(state_shape=obs_shape, hidden_sizes=[16]), action_shape=act_shape)
    critic = ContinuousCritic(preprocess_net=Net(state_shape=obs_shape, hidden_sizes=[16]))
    policy = ProbabilisticActorPolicy(actor=actor, dist_fn=_gaussian,
                                      action_space=env.action_space,
                                      observation_space=env.observation_space,
                                      # the action space is [-1, 1] already: clip, no scaling
                                      action_scaling=False, action_bound_method="clip")
    return PPO(policy=policy, critic=critic, optim=AdamOptimizerFactory(lr=3e-4))


@pytest.mark.parametrize("kind", ["single", "DummyVectorEnv", "SubprocVectorEnv"])
def test_collector_and_ppo_update(kind: str) -> None:
    torch.manual_seed(0)
    n_envs = 1 if kind == "single" else N_ENVS
    # "module:id" so that a worker process (SubprocVectorEnv) imports supercav_env first
    make = [lambda: gym.make("supercav_env:SupercavDepth-v0")] * n_envs
    # A single gym.Env is Tianshou's too: its Collector puts it in a DummyVectorEnv of one.
    envs = make[0]() if kind == "single" else getattr(tianshou_env, kind)(make)
    try:
        envs.reset(seed=0)
        algorithm = _ppo(gym.make("SupercavDepth-v0"))
        buffer = VectorReplayBuffer(N_STEPS, n_envs)
        collector = Collector(algorithm, envs, buffer)
        stats = collector.collect(n_step=N_STEPS, reset_before_collect=True)
    finally:
        envs.close()
    assert stats.n_collected_steps == N_STEPS
    # The untrained policy ends episodes: the collector saw them end and reset the envs.
    assert stats.n_collected_episodes > 0
    assert len(buffer) == N_STEPS
    data = buffer.sample(0)[0]  # everything, in order of the sub-buffers
    assert data.obs.shape == (N_STEPS, 7) and data.obs.dtype == np.float32
    assert data.act.shape == (N_STEPS, 1)
    assert data.terminated.dtype == bool and data.terminated.any()
    # The infos arrive as fixed-dtype arrays: an integer code per step, a cause where terminated.
    codes = data.info.termination
    assert codes.dtype == np.int64 and codes.shape == (N_STEPS,)
    assert set(codes[data.terminated].tolist()) <= {1, 2, 3}
    assert np.all(codes[~data.terminated] == 0)
    assert data.info.reward_terms.depth.dtype == np.float64
    with policy_within_training_step(algorithm.policy):  # what Tianshou's trainers do
        training = algorithm.update(buffer, batch_size=64, repeat=1)
    assert training.gradient_steps > 0
    assert math.isfinite(training.loss.mean) and math.isfinite(training.vf_loss.mean)
