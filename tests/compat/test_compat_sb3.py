"""Stable-Baselines3: check_env on the single env, and PPO for a few hundred steps on
DummyVecEnv, SubprocVecEnv and the native vector env behind train.vecenv's adapter."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest

sb3 = pytest.importorskip("stable_baselines3")
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_checker import check_env
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecMonitor

from train.vecenv import GymnasiumVecEnvAdapter

pytestmark = pytest.mark.compat

N_STEPS = 128  # per env: one PPO update, past the first episode ends of an untrained policy


class _Infos(BaseCallback):
    """Keeps every step's infos and dones as PPO's rollout saw them."""

    def __init__(self) -> None:
        super().__init__()
        self.infos: list[dict] = []
        self.dones = 0

    def _on_step(self) -> bool:
        self.infos.extend(self.locals["infos"])
        self.dones += int(np.sum(self.locals["dones"]))
        return True


def _train(venv) -> tuple[PPO, _Infos]:
    model = PPO("MlpPolicy", venv, n_steps=N_STEPS, batch_size=64, n_epochs=1, seed=0,
                policy_kwargs={"net_arch": [16]}, device="cpu")
    callback = _Infos()
    model.learn(total_timesteps=N_STEPS * venv.num_envs, callback=callback)
    # One update ran on what was collected: the losses exist and are finite.
    for key in ("train/loss", "train/value_loss", "train/policy_gradient_loss"):
        assert math.isfinite(model.logger.name_to_value[key]), key
    assert model.num_timesteps == N_STEPS * venv.num_envs
    # Monitor / VecMonitor saw whole episodes end and the env reset under SB3's autoreset.
    assert callback.dones > 0 and len(model.ep_info_buffer) > 0
    return model, callback


def test_check_env_single() -> None:
    env = gym.make("SupercavDepth-v0")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # check_env reports its findings as warnings
        check_env(env.unwrapped, warn=True)
        check_env(env, warn=True)


def _assert_integer_causes(infos: list[dict]) -> None:
    causes = {info["termination"] for info in infos}
    assert all(type(c) is int for c in causes), causes
    assert causes - {0}, "an untrained policy ends some episode by a termination"
    assert causes <= {0, 1, 2, 3}
    assert any("terminal_observation" in info for info in infos)


def test_ppo_dummy_vec_env() -> None:
    venv = make_vec_env("SupercavDepth-v0", n_envs=2, seed=0, vec_env_cls=DummyVecEnv)
    _, callback = _train(venv)
    _assert_integer_causes(callback.infos)


def test_ppo_subproc_vec_env() -> None:
    # SB3 starts its workers with forkserver, whose fresh interpreters have not imported
    # supercav_env: the "module:id" form makes gym.make import it (registering the id) first.
    venv = make_vec_env("supercav_env:SupercavDepth-v0", n_envs=2, seed=0,
                        vec_env_cls=SubprocVecEnv)
    try:
        _, callback = _train(venv)
    finally:
        venv.close()
    _assert_integer_causes(callback.infos)


def test_ppo_native_vector_env_adapter() -> None:
    adapter = GymnasiumVecEnvAdapter(gym.make_vec("SupercavDepth-v0", num_envs=4))
    _, callback = _train(VecMonitor(adapter))
    # The adapter passes SB3 its two keys only; the batched infos stay numeric arrays.
    assert any("terminal_observation" in info for info in callback.infos)
    termination = adapter.last_infos["termination"]
    assert termination.dtype == np.int64 and termination.shape == (4,)
