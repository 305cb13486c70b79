"""The previous action in the observation: what the wrapper appends (native vector env and single
envs alike), and that a trained agent deploys on the env's own observation with the same inputs
it was trained on."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import yaml
from stable_baselines3.common.vec_env import DummyVecEnv, VecFrameStack, VecNormalize

import supercav_env  # noqa: F401
import train
from train.config import parse_hyperparams
from train.policies import resolve_run
from train.previous_action import PreviousAction
from train.training import make_vec_env

RANDOMISED = {"domain_randomization": True}


def test_the_column_is_the_action_sent_last():
    """Clipped to [−1, 1], 0 at every episode's first step; a terminal observation carries the
    last action of its episode; the native vector env and single envs agree."""
    kwargs = {**RANDOMISED, "episode_time": 0.06}  # 3 steps: every episode ends at once
    native = PreviousAction(make_vec_env(3, kwargs, seed=5, vec="native"))
    dummy = PreviousAction(make_vec_env(3, kwargs, seed=5, vec="dummy"))
    assert native.observation_space.shape == (8,)
    assert (native.observation_space.low[7], native.observation_space.high[7]) == (-1.0, 1.0)
    a, b = native.reset(), dummy.reset()
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a[:, 7], [0.0, 0.0, 0.0])
    sent = [np.array([[0.3], [-2.0], [0.7]], np.float32), np.array([[-0.5], [1.5], [0.0]],
                                                                     np.float32)]
    for actions, seen in zip(sent, ([0.3, -1.0, 0.7], [-0.5, 1.0, 0.0])):
        (a, _, done, _), (b, _, _, _) = native.step(actions), dummy.step(actions)
        np.testing.assert_array_equal(a, b)
        np.testing.assert_allclose(a[:, 7], seen, atol=1e-7)
        assert not done.any()
    (a, _, done, infos), (b, _, _, _) = native.step(sent[0]), dummy.step(sent[0])
    np.testing.assert_array_equal(a, b)
    assert done.all()
    np.testing.assert_array_equal(a[:, 7], [0.0, 0.0, 0.0])  # the new episodes' first step
    np.testing.assert_allclose([info["terminal_observation"][7] for info in infos],
                               [0.3, -1.0, 0.7], atol=1e-7)


def test_previous_action_settings_are_checked():
    assert parse_hyperparams({"n_timesteps": 10}).previous_action is False
    assert parse_hyperparams({"n_timesteps": 10, "previous_action": True}).previous_action
    with pytest.raises(ValueError, match="previous_action must be true or false, got 1"):
        parse_hyperparams({"n_timesteps": 10, "previous_action": 1})
    with pytest.raises(ValueError, match="privileged_critic and previous_action cannot"):
        parse_hyperparams({"n_timesteps": 10, "previous_action": True,
                           "privileged_critic": True})


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_a_trained_agent_acts_as_on_its_training_inputs(tmp_path, algo):
    """Along randomised episodes (with and without the observation delay), the loaded policy on
    the env's 7 components gives the actions the model gives on the wrapped env it was trained
    on (previous action, then the stack of two, then VecNormalize), bit for bit."""
    hyperparams = train.config.load_hyperparams(algo)
    hyperparams.pop("opening_limit", None)  # the network's own actions are checked
    hyperparams.update(previous_action=True, frame_stack=2, env_kwargs=RANDOMISED, candidates=1,
                       normalize="dict(norm_obs=True, norm_reward=False)")
    if algo == "sac":
        hyperparams["learning_starts"] = 64
    conf = tmp_path / f"{algo}.yml"
    conf.write_text(yaml.safe_dump({"SupercavDepth-v0": hyperparams}))
    run = train.train(algo, timesteps=512, n_envs=2, out=tmp_path / algo, seed=3,
                      progress_bar=False, eval_every=256, checkpoint_every=256,
                      hyperparams_file=conf)
    policy = train.load_policy(f"{algo}={run}")
    assert (policy.frame_stack, policy.previous_action) == (2, True)
    assert policy.model.observation_space.shape == (16,)

    env = gym.make("SupercavDepth-v0", **RANDOMISED)
    wrapped = VecNormalize.load(str(resolve_run(run)[1]), VecFrameStack(PreviousAction(
        DummyVecEnv([lambda: gym.make("SupercavDepth-v0", **RANDOMISED)])), 2))
    wrapped.training = False
    delays = set()
    for seed in (0, 1, 2, 3):
        obs, _ = env.reset(seed=seed)
        delays.add(env.unwrapped.true_observation_delay)
        wrapped.seed(seed)
        seen = wrapped.reset()
        state, start = None, True
        for _ in range(12):
            expected, _ = policy.model.predict(seen, deterministic=True)
            action, state = policy.predict(obs, state=state, episode_start=np.array([start]),
                                           deterministic=True)
            start = False
            np.testing.assert_array_equal(action, expected[0])
            assert state.shape == (1, 17)
            assert state[0, -1] == np.clip(expected[0, 0], -1.0, 1.0)
            obs, _, terminated, truncated, _ = env.step(action)
            seen, _, done, _ = wrapped.step(expected)
            assert not (terminated or truncated or done[0])
    assert delays == {0, 1}
    checkpoint = run / "checkpoints" / "rl_model_256_steps.zip"
    train.load_policy(f"{algo}={checkpoint}").predict(obs)  # a checkpoint deploys the same way
