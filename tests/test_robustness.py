"""Robustness: random valid vehicles and actions never break the env; copies continue
identically; the env runs in subprocess vector envs."""

from __future__ import annotations

import copy
import math
import pickle

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import supercav_env  # noqa: F401
from supercav_env import SupercavDepthEnv, VehicleParams
from supercav_env.params import HYDRODYNAMIC_FIELDS
from supercav_env.task import TERMINATION_CAUSES

SCALED = HYDRODYNAMIC_FIELDS + ("mass", "inertia", "speed", "length", "rudder_conversion_time")


@st.composite
def vehicles(draw) -> VehicleParams:
    """Vehicles within ±30 % of the defaults, redrawn where the trim is infeasible."""
    nominal = VehicleParams()
    factors = {name: draw(st.floats(0.7, 1.3)) for name in SCALED}
    changes = {name: getattr(nominal, name) * f for name, f in factors.items()}
    changes["weight_ramp"] = ((math.inf, nominal.weight_ramp[0][1] * draw(st.floats(0.7, 1.3))),)
    try:
        return VehicleParams(**changes)
    except ValueError as error:
        assert "infeasible trim" in str(error)
        from hypothesis import reject
        reject()


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(params=vehicles(), seed=st.integers(0, 2**31 - 1),
       period=st.sampled_from([0.005, 0.01, 0.02, 0.05, 0.24]),
       actions=st.lists(st.floats(-3.0, 3.0), min_size=1, max_size=60),
       alpha_limit_ends=st.booleans(), noise=st.sampled_from([0.0, 0.05]))
def test_random_vehicles_and_actions_stay_finite_and_end_by_documented_causes(
        params, seed, period, actions, alpha_limit_ends, noise) -> None:
    env = SupercavDepthEnv(params=params, control_period=period, observation_noise=noise,
                           terminate_on_alpha_limit=alpha_limit_ends)
    obs, info = env.reset(seed=seed)
    assert env.observation_space.contains(obs)
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(np.array([a], np.float32))
        assert env.observation_space.contains(obs)
        assert math.isfinite(reward)
        assert all(math.isfinite(v) for k, v in info.items() if k != "reward_terms")
        assert isinstance(info["termination"], int)
        assert all(math.isfinite(v) for v in info["reward_terms"].values())
        if terminated:
            assert 1 <= info["termination"] < len(TERMINATION_CAUSES)
            if not alpha_limit_ends:
                assert TERMINATION_CAUSES[info["termination"]] != "alpha_limit"
            break
        assert info["termination"] == 0
        if truncated:
            assert info["time"] >= env.episode_time - 1e-9
            break


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), actions=st.lists(st.floats(-1, 1), min_size=5,
                                                       max_size=40))
def test_domain_randomized_episodes_stay_finite(seed, actions) -> None:
    env = SupercavDepthEnv(domain_randomization=True)
    obs, _ = env.reset(seed=seed)
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(np.array([a], np.float32))
        assert env.observation_space.contains(obs) and math.isfinite(reward)
        if terminated or truncated:
            break


def _continue(env: gym.Env, actions) -> list:
    return [env.step(np.array([a], np.float32)) for a in actions]


@pytest.mark.parametrize("kwargs", [{}, {"domain_randomization": True, "observation_noise": 0.02}])
@pytest.mark.parametrize("clone", [copy.deepcopy, lambda e: pickle.loads(pickle.dumps(e))])
def test_copies_continue_bitwise_identically(kwargs, clone) -> None:
    env = gym.make("SupercavDepth-v0", **kwargs)
    env.reset(seed=9)
    _continue(env, [0.1, -0.2, 0.05] * 10)
    twin = clone(env)
    actions = np.sin(np.arange(60) * 0.3) * 0.3
    a, b = _continue(env, actions), _continue(twin, actions)
    for (o1, r1, te1, tr1, i1), (o2, r2, te2, tr2, i2) in zip(a, b):
        assert o1.tobytes() == o2.tobytes() and r1 == r2 and (te1, tr1) == (te2, tr2)
        assert i1 == i2
    # and the next episode too (same random stream)
    assert env.reset()[0].tobytes() == twin.reset()[0].tobytes()


def test_async_vector_env() -> None:
    envs = gym.make_vec("supercav_env:SupercavDepth-v0", num_envs=2, vectorization_mode="async")
    sync = gym.make_vec("SupercavDepth-v0", num_envs=2, vectorization_mode="sync")
    try:
        np.testing.assert_array_equal(envs.reset(seed=4)[0], sync.reset(seed=4)[0])
        a = np.full((2, 1), 0.2, np.float32)
        for _ in range(5):
            np.testing.assert_array_equal(envs.step(a)[0], sync.step(a)[0])
    finally:
        envs.close()


@pytest.mark.parametrize("start_method", ["forkserver", "spawn"])
def test_sb3_subproc_vec_env(start_method: str) -> None:
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    venv = make_vec_env("supercav_env:SupercavDepth-v0", n_envs=2, seed=1,
                        vec_env_cls=SubprocVecEnv, vec_env_kwargs={"start_method": start_method})
    try:
        obs = venv.reset()
        assert obs.shape == (2, 7)
        obs, rewards, dones, infos = venv.step(np.zeros((2, 1), np.float32))
        assert np.isfinite(rewards).all() and "depth" in infos[0]
    finally:
        venv.close()
