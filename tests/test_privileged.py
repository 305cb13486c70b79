"""The privileged critic: what the critic is shown per episode (native vector env and single envs
alike), that the policy cannot read it, and that a trained agent deploys on the env's own
observation."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
import yaml

import supercav_env  # noqa: F401
import train
from supercav_env.params import VehicleParams
from train.config import parse_hyperparams
from train.privileged import (
    N_PRIVILEGED,
    PRIVILEGED_NAMES,
    PrivilegedObservation,
    privileged_features,
)
from train.training import make_vec_env

RANDOMISED = {"domain_randomization": True}


def privileged_run(algo, folder, timesteps, seed, **changes):
    """A short run of ``algo``'s shipped recipe with the privileged critic, one candidate, no
    opening limit (the network's own actions are checked)."""
    hyperparams = train.config.load_hyperparams(algo)
    hyperparams.pop("opening_limit", None)
    hyperparams.update(privileged_critic=True, env_kwargs=RANDOMISED, candidates=1, **changes)
    conf = folder / f"{algo}.yml"
    conf.write_text(yaml.safe_dump({"SupercavDepth-v0": hyperparams}))
    return train.train(algo, timesteps=timesteps, n_envs=2, out=folder / algo, seed=seed,
                       progress_bar=False, eval_every=256, checkpoint_every=256,
                       hyperparams_file=conf)


def test_features_of_a_known_vehicle():
    nominal = VehicleParams()
    drawn = VehicleParams(mass=nominal.mass * 1.04, rudder_conversion_time=0.030,
                          lift_rudder=nominal.lift_rudder * 0.9)
    row = privileged_features([drawn, nominal], nominal, [1, 0], [0.005, 0.0])
    assert row.shape == (2, N_PRIVILEGED) and row.dtype == np.float32
    named = dict(zip(PRIVILEGED_NAMES, row[0].tolist()))
    np.testing.assert_allclose(
        [named["mass"], named["rudder_conversion_time"], named["lift_rudder"],
         named["observation_delay"], named["observation_noise"], named["speed"]],
        [0.2, 2.5, -0.5, 1.0, 0.5, 0.0], atol=1e-6)
    np.testing.assert_array_equal(row[1], np.zeros(N_PRIVILEGED))


def test_vector_env_attributes_are_the_single_envs():
    """Vehicle i of the vector env reset with seed s draws what a single env reset with seed
    s + i draws, and says so in the same attributes."""
    vec = gym.make_vec("SupercavDepth-v0", num_envs=6, **RANDOMISED)
    vec.reset(seed=11)
    single = gym.make("SupercavDepth-v0", **RANDOMISED).unwrapped
    delays = []
    for i in range(6):
        single.reset(seed=11 + i)
        assert vec.unwrapped.true_params[i] == single.true_params
        assert vec.unwrapped.true_observation_delay[i] == single.true_observation_delay
        assert vec.unwrapped.true_observation_noise[i] == single.true_observation_noise
        delays.append(single.true_observation_delay)
    assert set(delays) == {0, 1}  # both kinds of episode among these six
    nominal = gym.make("SupercavDepth-v0").unwrapped
    nominal.reset(seed=0)
    assert (nominal.true_observation_delay, nominal.true_observation_noise) == (0, 0.0)


def test_wrapper_reads_each_episode_on_native_and_dummy_envs():
    """The same features on the native vector env and on DummyVecEnv's single envs, re-read where
    an episode starts; a terminal observation carries the features of the episode it ends."""
    kwargs = {**RANDOMISED, "episode_time": 0.06}  # 3 steps: several episode ends
    native = PrivilegedObservation(make_vec_env(3, kwargs, seed=5, vec="native"))
    dummy = PrivilegedObservation(make_vec_env(3, kwargs, seed=5, vec="dummy"))
    a, b = native.reset(), dummy.reset()
    assert a.shape == (3, 7 + N_PRIVILEGED)
    np.testing.assert_array_equal(a, b)
    first = a[:, 7:].copy()
    actions = np.full((3, 1), 0.2, dtype=np.float32)
    for _ in range(3):
        (a, _, done, infos), (b, _, _, _) = native.step(actions), dummy.step(actions)
        np.testing.assert_array_equal(a, b)
    assert done.all()
    for i in range(3):
        np.testing.assert_array_equal(infos[i]["terminal_observation"][7:], first[i])
    assert not np.array_equal(a[:, 7:], first)  # the new episodes' vehicles


def test_the_policy_cannot_read_the_privileged_columns(tmp_path):
    """A trained agent: its action does not move with the privileged columns, its value does;
    the loaded policy acts on the env's 7 components as the model on zeros in the others."""
    run = privileged_run("ppo", tmp_path, timesteps=512, seed=2)
    policy = train.load_policy(f"ppo={run}")
    model = policy.model
    assert model.observation_space.shape == (7 + N_PRIVILEGED,)
    assert policy.privileged == N_PRIVILEGED and policy.frame_stack == 1

    env = gym.make("SupercavDepth-v0")
    obs = np.stack([env.reset(seed=s)[0] for s in range(6)])
    rng = np.random.default_rng(0)
    zeros = np.concatenate([obs, np.zeros((6, N_PRIVILEGED), np.float32)], axis=1)
    noise = np.concatenate([obs, rng.normal(size=(6, N_PRIVILEGED)).astype(np.float32)], axis=1)
    expected, _ = model.predict(zeros, deterministic=True)
    np.testing.assert_array_equal(model.predict(noise, deterministic=True)[0], expected)
    np.testing.assert_array_equal(policy.predict(obs)[0], expected)
    # one observation against the model on one: on some machines of this kind the model's
    # action for one observation differs in its last bit from the same row of a batch of six
    np.testing.assert_array_equal(policy.predict(obs[0])[0],
                                  model.predict(zeros[0], deterministic=True)[0])
    with torch.no_grad():
        values = model.policy.predict_values(torch.as_tensor(np.concatenate([zeros, noise])))
    assert not torch.equal(values[:6], values[6:])
    checkpoint = run / "checkpoints" / "rl_model_256_steps.zip"
    train.load_policy(f"ppo={checkpoint}").predict(obs)  # a checkpoint deploys the same way


def test_privileged_critic_settings_are_checked():
    assert parse_hyperparams({"n_timesteps": 10}).privileged_critic is False
    assert parse_hyperparams({"n_timesteps": 10, "privileged_critic": True}).privileged_critic
    with pytest.raises(ValueError, match="privileged_critic must be true or false, got 'yes'"):
        parse_hyperparams({"n_timesteps": 10, "privileged_critic": "yes"})
    with pytest.raises(ValueError, match="privileged_critic needs frame_stack 1"):
        parse_hyperparams({"n_timesteps": 10, "privileged_critic": True, "frame_stack": 2})
    with pytest.raises(ValueError, match="policy must be 'MlpPolicy'"):
        parse_hyperparams({"n_timesteps": 10, "privileged_critic": True, "policy": "CnnPolicy"})


def test_sac_with_a_privileged_critic_deploys_on_the_env_observation(tmp_path):
    """SAC: the actor is blind to the privileged columns, the twin Q-networks are not."""
    run = privileged_run("sac", tmp_path, timesteps=256, seed=1, learning_starts=64)
    policy = train.load_policy(f"sac={run}")
    model = policy.model
    assert policy.privileged == N_PRIVILEGED
    env = gym.make("SupercavDepth-v0")
    obs = np.stack([env.reset(seed=s)[0] for s in range(4)])
    zeros = np.concatenate([obs, np.zeros((4, N_PRIVILEGED), np.float32)], axis=1)
    noise = zeros.copy()
    noise[:, 7:] = np.random.default_rng(1).normal(size=(4, N_PRIVILEGED))
    expected, _ = model.predict(zeros, deterministic=True)
    np.testing.assert_array_equal(model.predict(noise, deterministic=True)[0], expected)
    np.testing.assert_array_equal(policy.predict(obs)[0], expected)
    actions = torch.as_tensor(expected)
    with torch.no_grad():
        q_zeros = model.critic(torch.as_tensor(zeros), actions)[0]
        q_noise = model.critic(torch.as_tensor(noise), actions)[0]
    assert not torch.equal(q_zeros, q_noise)
