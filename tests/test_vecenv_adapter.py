"""train.vecenv.GymnasiumVecEnvAdapter: the native vector env as an SB3 VecEnv, equal to
DummyVecEnv of single envs."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor

import supercav_env  # noqa: F401
from supercav_env import SupercavDepthEnv
from train.vecenv import GymnasiumVecEnvAdapter


def _make_pair(n: int, seed: int, **kwargs):
    adapter = GymnasiumVecEnvAdapter(gym.make_vec("SupercavDepth-v0", num_envs=n, **kwargs))
    dummy = DummyVecEnv([lambda: SupercavDepthEnv(**kwargs) for _ in range(n)])
    adapter.seed(seed)
    dummy.seed(seed)
    return adapter, dummy


@pytest.mark.parametrize("kwargs", [{}, {"control_period": 0.24, "observation_noise": 0.01}])
def test_adapter_equals_dummy_vec_env_across_episode_ends(kwargs) -> None:
    adapter, dummy = _make_pair(5, 11, **kwargs)
    o1, o2 = adapter.reset(), dummy.reset()
    np.testing.assert_array_equal(o1, o2)
    rng = np.random.default_rng(0)
    ended = truncated = 0
    for _ in range(300):
        a = rng.uniform(-0.6, 0.6, (5, 1)).astype(np.float32)
        o1, r1, d1, i1 = adapter.step(a)
        o2, r2, d2, i2 = dummy.step(a)
        np.testing.assert_array_equal(d1, d2)
        np.testing.assert_allclose(o1, o2, rtol=0, atol=2e-6)
        np.testing.assert_allclose(r1, r2, rtol=1e-6, atol=1e-9)
        for k in np.flatnonzero(d1):
            np.testing.assert_allclose(i1[k]["terminal_observation"],
                                       i2[k]["terminal_observation"], rtol=0, atol=2e-6)
            assert i1[k]["TimeLimit.truncated"] == i2[k]["TimeLimit.truncated"]
            truncated += i1[k]["TimeLimit.truncated"]
        ended += int(d1.sum())
    assert ended >= 5


def test_adapter_runs_ppo_with_vec_monitor() -> None:
    venv = VecMonitor(GymnasiumVecEnvAdapter(gym.make_vec("SupercavDepth-v0", num_envs=4)))
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(1024)  # 256 steps per env: every env finishes at least one 200-step episode
    assert model.num_timesteps >= 1024
    assert len(model.ep_info_buffer) >= 4
    assert all(1 <= ep["l"] <= 200 and np.isfinite(ep["r"]) for ep in model.ep_info_buffer)


def test_adapter_refuses_same_step_autoreset() -> None:
    venv = gym.make_vec("SupercavDepth-v0", num_envs=2, vectorization_mode="sync",
                        vector_kwargs={"autoreset_mode": gym.vector.AutoresetMode.SAME_STEP})
    with pytest.raises(ValueError, match="next-step autoreset"):
        GymnasiumVecEnvAdapter(venv)
