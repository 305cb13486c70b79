"""TorchRL: GymEnv / GymWrapper around the single env, SerialEnv of two, and a Gymnasium
SyncVectorEnv with same-step autoreset; check_env_specs on each, rollouts of a few hundred
steps, and a Collector with a tiny policy.

Two limits of TorchRL 0.15 (docs/compatibility.md): its GymWrapper takes Gymnasium vector
envs with same-step autoreset (or none) only, so it refuses the native vector env (next-step);
and it registers every info key of a Gymnasium vector env, which fails on the nested
``reward_terms`` dict, so that path needs the infos flat (``_FlatRewardTerms`` below)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.vector import AutoresetMode, SyncVectorEnv
from torch import nn

pytest.importorskip("torchrl")
from tensordict.nn import TensorDictModule
from torchrl.collectors import Collector
from torchrl.data import Unbounded
from torchrl.envs import GymEnv, GymWrapper, SerialEnv
from torchrl.envs.libs.gym import default_info_dict_reader
from torchrl.envs.utils import check_env_specs

pytestmark = pytest.mark.compat

STEPS = 300


class _NumpyInfoReader(default_info_dict_reader):
    """TorchRL's info reader takes ``value.dtype``: the single env's infos are Python numbers,
    so each is made a numpy scalar first."""

    def __call__(self, info_dict, tensordict):
        return super().__call__({k: np.asarray(info_dict[k]) for k in self.keys}, tensordict)


def _termination_reader() -> _NumpyInfoReader:
    return _NumpyInfoReader(["termination", "depth_error"],
                            spec=[Unbounded((), dtype=torch.int64),
                                  Unbounded((), dtype=torch.float64)])


def _single(kind: str):
    env = (GymEnv("SupercavDepth-v0") if kind == "GymEnv"
           else GymWrapper(gym.make("SupercavDepth-v0")))
    return env.set_info_dict_reader(_termination_reader())


def _assert_rollout(td, batch: tuple[int, ...]) -> None:
    assert td["observation"].shape == (*batch, 7) and td["observation"].dtype == torch.float32
    assert td["action"].shape == (*batch, 1)
    nxt = td["next"]
    assert nxt["reward"].shape == (*batch, 1) and torch.isfinite(nxt["reward"]).all()
    terminated = nxt["terminated"][..., 0]
    assert nxt["done"].any() and terminated.any(), "an untrained policy ends some episode"
    codes = nxt["termination"]
    assert codes.dtype == torch.int64 and codes.shape == batch
    assert set(codes[terminated].tolist()) <= {1, 2, 3}
    assert (codes[~terminated] == 0).all()


@pytest.mark.parametrize("kind", ["GymEnv", "GymWrapper"])
def test_single_env(kind: str) -> None:
    env = _single(kind)
    env.set_seed(0)
    check_env_specs(env)
    # break_when_any_done=False: TorchRL resets the env itself at every episode end
    td = env.rollout(STEPS, break_when_any_done=False)
    assert td.batch_size == (STEPS,)
    _assert_rollout(td, (STEPS,))
    # After an end the next step starts from a reset: the depth error is a fresh start's
    # (within the start perturbation of 0.3 m), not the end's.
    ends = torch.nonzero(td["next", "done"][:-1, 0])[:, 0]
    assert (td["next", "depth_error"][ends + 1].abs() <= 0.3 + 0.05).all()
    env.close()


def _policy() -> TensorDictModule:
    net = nn.Sequential(nn.Linear(7, 16), nn.Tanh(), nn.Linear(16, 1), nn.Tanh())
    return TensorDictModule(net, in_keys=["observation"], out_keys=["action"])


def test_serial_env_and_collector() -> None:
    torch.manual_seed(0)
    env = SerialEnv(2, lambda: _single("GymEnv"))
    env.set_seed(0)
    check_env_specs(env)
    _assert_rollout(env.rollout(STEPS, break_when_any_done=False), (2, STEPS))
    collector = Collector(env, _policy(), frames_per_batch=200, total_frames=400,
                          auto_register_policy_transforms=False)  # a stateless policy
    batches = list(collector)
    collector.shutdown()
    assert len(batches) == 2
    for td in batches:
        assert td.batch_size == (2, 100)
        assert torch.isfinite(td["action"]).all() and (td["action"].abs() <= 1).all()
    # The collector's trajectory ids: new ones past the first two mean episodes ended and the
    # envs were reset under the collector.
    ids = torch.cat([td["collector", "traj_ids"].flatten() for td in batches])
    assert ids.unique().numel() > 2


class _FlatRewardTerms(gym.Wrapper):
    """The ``reward_terms`` dict as top-level ``reward_<term>`` infos (TorchRL's vector path
    reads every info key and cannot take a nested dict of arrays)."""

    @staticmethod
    def _flat(info: dict) -> dict:
        info = dict(info)
        info.update({f"reward_{k}": v for k, v in info.pop("reward_terms").items()})
        return info

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        return obs, self._flat(info)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs, reward, terminated, truncated, self._flat(info)


def test_gymnasium_sync_vector_env_same_step() -> None:
    envs = SyncVectorEnv([lambda: _FlatRewardTerms(gym.make("SupercavDepth-v0"))] * 3,
                         autoreset_mode=AutoresetMode.SAME_STEP)
    env = GymWrapper(envs)  # registers every info key, final observations included
    env.set_seed(0)
    check_env_specs(env)
    td = env.rollout(STEPS, break_when_any_done=False)
    assert td.batch_size == (3, STEPS)
    _assert_rollout(td, (3, STEPS))
    assert td["next", "reward_depth"].dtype == torch.float64
    env.close()


def test_native_vector_env_is_refused_by_name() -> None:
    # Next-step autoreset is not among TorchRL's modes: it says so (the env's autoreset_mode
    # attribute), which the docs' workarounds above answer.
    with pytest.raises(RuntimeError, match="auto-reset mode"):
        GymWrapper(gym.make_vec("SupercavDepth-v0", num_envs=2))
