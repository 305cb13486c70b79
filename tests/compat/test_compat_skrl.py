"""skrl: its Gymnasium wrapper (`wrap_env`) around the single env and the native vector env,
a rollout through each, and skrl's PPO trained for a few hundred steps on each."""

from __future__ import annotations

import math

import gymnasium as gym
import pytest
import torch
from torch import nn

pytest.importorskip("skrl")
from skrl.agents.torch import ExperimentCfg
from skrl.agents.torch.ppo import PPO, PPO_CFG
from skrl.envs.wrappers.torch import wrap_env
from skrl.memories.torch import RandomMemory
from skrl.models.torch import DeterministicMixin, GaussianMixin, Model
from skrl.trainers.torch import SequentialTrainer

pytestmark = pytest.mark.compat

N_VEC = 4


def _make(vectorised: bool):
    if vectorised:
        return wrap_env(gym.make_vec("SupercavDepth-v0", num_envs=N_VEC), wrapper="gymnasium")
    return wrap_env(gym.make("SupercavDepth-v0"), wrapper="gymnasium")


@pytest.mark.parametrize("vectorised", [False, True], ids=["single", "vector"])
def test_wrap_env_rollout(vectorised: bool) -> None:
    env = _make(vectorised)
    n = N_VEC if vectorised else 1
    assert env.num_envs == n and env.observation_space.shape == (7,)
    obs, info = env.reset()
    assert obs.shape == (n, 7) and obs.dtype == torch.float32
    generator = torch.Generator().manual_seed(0)
    ends, causes, after_end = 0, set(), []
    done = torch.zeros(n, dtype=torch.bool)
    for _ in range(300):
        obs, reward, terminated, truncated, info = env.step(
            torch.rand((n, 1), generator=generator) * 2 - 1)
        assert obs.shape == (n, 7) and obs.dtype == torch.float32
        assert reward.shape == (n, 1) and terminated.shape == truncated.shape == (n, 1)
        assert terminated.dtype == torch.bool and torch.isfinite(reward).all()
        if vectorised:
            # The native vector env autoresets on the next step: skrl passes that step on as it
            # is, the new episode's first observation with reward 0 (docs/compatibility.md).
            after_end.extend(reward[done, 0].tolist())
            # Its infos are numeric arrays: one tensor each, no copy of an object array.
            assert torch.as_tensor(info["termination"]).dtype == torch.int64
            causes.update(info["termination"][terminated[:, 0].numpy()].tolist())
        else:
            assert type(info["termination"]) is int
            if terminated.any():
                causes.add(info["termination"])
        done = (terminated | truncated)[:, 0]
        ends += int(done.sum())
        if not vectorised and done.any():
            obs, info = env.reset()  # skrl leaves the single env's reset to its trainer
    assert ends > 0 and causes and causes <= {1, 2, 3}, (ends, causes)
    if vectorised:
        assert after_end and all(r == 0.0 for r in after_end)
    env.close()


class _Policy(GaussianMixin, Model):
    def __init__(self, observation_space, action_space, device):
        Model.__init__(self, observation_space=observation_space, action_space=action_space,
                       device=device)
        GaussianMixin.__init__(self, clip_actions=True)
        self.net = nn.Sequential(nn.Linear(self.num_observations, 16), nn.Tanh(),
                                 nn.Linear(16, self.num_actions))
        self.log_std = nn.Parameter(torch.full((self.num_actions,), -1.0))

    def compute(self, inputs, role=""):
        return self.net(inputs["observations"]), {"log_std": self.log_std}


class _Value(DeterministicMixin, Model):
    def __init__(self, observation_space, action_space, device):
        Model.__init__(self, observation_space=observation_space, action_space=action_space,
                       device=device)
        DeterministicMixin.__init__(self)
        self.net = nn.Sequential(nn.Linear(self.num_observations, 16), nn.Tanh(),
                                 nn.Linear(16, 1))

    def compute(self, inputs, role=""):
        return self.net(inputs["observations"]), {}


@pytest.mark.parametrize("vectorised", [False, True], ids=["single", "vector"])
def test_ppo_trains(vectorised: bool, tmp_path) -> None:
    torch.manual_seed(0)
    env = _make(vectorised)
    rollouts = 64
    spaces = {"observation_space": env.observation_space, "action_space": env.action_space,
              "device": env.device}
    models = {"policy": _Policy(**spaces), "value": _Value(**spaces)}
    cfg = PPO_CFG(rollouts=rollouts, learning_epochs=2, mini_batches=2,
                  experiment=ExperimentCfg(directory=str(tmp_path), write_interval=0,
                                           checkpoint_interval=0))
    memory = RandomMemory(memory_size=rollouts, num_envs=env.num_envs, device=env.device)
    agent = PPO(models=models, memory=memory, cfg=cfg, **spaces)
    trainer = SequentialTrainer(env=env, agents=agent,
                                cfg={"timesteps": 3 * rollouts, "headless": True,
                                     "disable_progressbar": True,
                                     # at exit, skrl would log to pytest's closed streams
                                     "close_environment_at_exit": False})
    try:
        trainer.train()
    finally:
        env.close()
    # Three updates, each with finite losses; the memory holds a full rollout of every env.
    for key in ("Loss / Policy loss", "Loss / Value loss"):
        values = agent.tracking_data[key]
        assert len(values) == 3 and all(math.isfinite(v) for v in values), (key, values)
    observations = memory.get_tensor_by_name("observations")
    assert observations.shape == (rollouts, env.num_envs, 7)
    assert torch.isfinite(observations).all()
    # Episodes ended inside the rollouts (an untrained policy tips the vehicle over early).
    assert memory.get_tensor_by_name("terminated").any()
