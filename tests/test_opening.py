"""`baselines.OpeningLimit`: the first commands of every episode clipped, the rest untouched."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from baselines import PID, OpeningLimit
from supercav_env import ENV_ID


class Counting:
    """A stand-in policy: action ±0.9 by row parity, and a state that counts its calls per row
    (reset where ``episode_start``), to check that the inner state is passed through."""

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.atleast_2d(observation)
        calls = np.zeros(len(obs), int) if state is None else state.copy()
        if episode_start is not None:
            calls[np.asarray(episode_start, bool).reshape(-1)] = 0
        action = np.where(np.arange(len(obs)) % 2 == 0, 0.9, -0.9).astype(np.float32)
        action = action.reshape(1) if np.ndim(observation) == 1 else action.reshape(-1, 1)
        return action, calls + 1


def test_the_first_steps_of_each_episode_are_clipped_and_the_rest_pass():
    limited = OpeningLimit(Counting(), steps=3, bound=0.4)
    obs = np.zeros((3, 7), np.float32)
    seen, state = [], None
    starts = [[True] * 3, [False] * 3, [False, True, False], [False] * 3, [False] * 3]
    for start in starts:
        action, state = limited.predict(obs, state=state, episode_start=np.array(start))
        seen.append(action[:, 0].copy())
    seen = np.array(seen)  # (call, row); rows 0 and 2 ask for 0.9, row 1 for -0.9
    lo, hi = np.float32(0.4), np.float32(0.9)
    np.testing.assert_array_equal(seen[:, 0], [lo, lo, lo, hi, hi])
    np.testing.assert_array_equal(seen[:, 2], [lo, lo, lo, hi, hi])
    # row 1 restarted at call 2, so its calls 2-4 are its new episode's first three
    np.testing.assert_array_equal(seen[:, 1], [-lo] * 5)
    taken, inner = state
    np.testing.assert_array_equal(taken, [5, 3, 5])
    np.testing.assert_array_equal(inner, [5, 3, 5])  # the inner policy's own state, passed back
    assert seen.dtype == np.float32


def test_a_single_observation_and_no_limit():
    action, (taken, _) = OpeningLimit(Counting(), steps=1, bound=0.5).predict(np.zeros(7))
    assert action.shape == (1,) and action[0] == np.float32(0.5) and taken.tolist() == [1]
    action, _ = OpeningLimit(Counting(), steps=0, bound=0.5).predict(np.zeros((2, 7)))
    np.testing.assert_array_equal(action[:, 0], np.float32([0.9, -0.9]))


def test_the_pid_opening_is_held_within_the_bound_then_free():
    """On a large start the tuned PID opens beyond 0.4 of the rudder's authority; limited, its
    first three actions are within ±0.4 and a later one passes 0.4 again."""
    env = gym.make(ENV_ID)
    pid = PID.from_env(env)
    start_depth = env.unwrapped.target_depth + 0.3  # 0.3 m off, the nominal scenario's widest
    obs, _ = env.reset(seed=0, options={"state": {"depth": start_depth}})
    raw, _ = pid.predict(obs, episode_start=True)
    assert abs(float(raw[0])) > 0.4
    limited = OpeningLimit(PID.from_env(env), steps=3, bound=0.4)
    actions, state, start = [], None, True
    for _ in range(30):
        action, state = limited.predict(obs, state=state, episode_start=start)
        start = False
        actions.append(float(action[0]))
        obs, _, terminated, truncated, _ = env.step(action)
        assert not (terminated or truncated)
    assert max(abs(a) for a in actions[:3]) <= np.float32(0.4)
    assert max(abs(a) for a in actions[3:]) > 0.4


@pytest.mark.parametrize("kwargs, match", [
    ({"steps": -1, "bound": 0.4}, r"steps must be an int >= 0, got -1"),
    ({"steps": 1.5, "bound": 0.4}, r"steps must be an int >= 0, got 1.5"),
    ({"steps": True, "bound": 0.4}, r"steps must be an int >= 0, got True"),
    ({"steps": 3, "bound": 0.0}, r"bound must be a number in \(0, 1\], got 0.0"),
    ({"steps": 3, "bound": 1.5}, r"bound must be a number in \(0, 1\], got 1.5"),
    ({"steps": 3, "bound": "0.4"}, r"bound must be a number in \(0, 1\], got '0.4'"),
])
def test_bad_arguments_are_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        OpeningLimit(Counting(), **kwargs)


def test_bad_policy_state_and_episode_start_are_named():
    with pytest.raises(TypeError, match="policy must have a predict method, got int"):
        OpeningLimit(3, steps=3, bound=0.4)
    limited = OpeningLimit(Counting(), steps=3, bound=0.4)
    obs = np.zeros((2, 7), np.float32)
    with pytest.raises(ValueError, match=r"state must be the \(steps_taken, policy_state\) pair"):
        limited.predict(obs, state=np.zeros(2))
    with pytest.raises(ValueError, match=r"steps_taken must have shape \(2,\).*got shape \(3,\)"):
        limited.predict(obs, state=(np.zeros(3), None))
    with pytest.raises(ValueError, match=r"episode_start must have shape \(2,\).*got shape \(3,\)"):
        limited.predict(obs, episode_start=np.ones(3, bool))


class Recorder(gym.Env):
    """A stand-in env whose episodes last ``length`` steps; it records every action it is sent."""

    observation_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def __init__(self, length):
        self.length, self.sent, self.t = length, [], 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return np.zeros(1, np.float32), {}

    def step(self, action):
        self.sent.append(float(action[0]))
        self.t += 1
        return np.zeros(1, np.float32), 0.0, self.t == self.length, False, {}


def test_training_envs_take_the_first_steps_of_each_episode_clipped():
    """`train.opening.OpeningLimitVecEnv`: each env's first commands of every episode arrive
    clipped, the later ones as sent, and an env's count restarts where its episode ends."""
    from stable_baselines3.common.vec_env import DummyVecEnv

    from train.opening import OpeningLimitVecEnv
    venv = OpeningLimitVecEnv(DummyVecEnv([lambda: Recorder(4), lambda: Recorder(5)]),
                              steps=3, bound=0.4)
    venv.reset()
    for _ in range(6):
        venv.step(np.array([[0.9], [-0.9]], np.float32))
    sent = [[np.float32(a) for a in env_sent] for env_sent in venv.get_attr("sent")]
    lo, hi = np.float32(0.4), np.float32(0.9)
    assert sent[0] == [lo, lo, lo, hi, lo, lo]  # its second episode began at the fifth step
    assert sent[1] == [-lo, -lo, -lo, -hi, -hi, -lo]  # and this one's at the sixth
    venv.step(np.array([[0.9], [-0.9]], np.float32))  # env 0's third step: its next is free
    venv.reset()
    venv.step(np.array([[0.9], [-0.9]], np.float32))
    assert np.float32(venv.get_attr("sent")[0][-1]) == lo  # reset restarts every count
    with pytest.raises(ValueError, match=r"bound must be a number in \(0, 1\], got 2"):
        OpeningLimitVecEnv(venv, steps=3, bound=2)


def test_training_and_flight_clip_the_same_steps_across_episodes():
    """The same policy, limited in flight (`OpeningLimit` with ``episode_start`` from the VecEnv's
    dones) and in training (raw actions into `OpeningLimitVecEnv`): the envs receive the same
    commands, episode after episode."""
    from stable_baselines3.common.vec_env import DummyVecEnv

    from train.opening import OpeningLimitVecEnv

    def envs():
        return DummyVecEnv([lambda: Recorder(4), lambda: Recorder(7)])

    flown, limited = envs(), OpeningLimit(Counting(), steps=3, bound=0.4)
    obs, state, start = flown.reset(), None, np.ones(2, bool)
    for _ in range(15):
        action, state = limited.predict(obs, state=state, episode_start=start)
        obs, _, start, _ = flown.step(action)
    trained, raw = OpeningLimitVecEnv(envs(), steps=3, bound=0.4), Counting()
    obs = trained.reset()
    for _ in range(15):
        trained.step(raw.predict(obs)[0])
    assert flown.get_attr("sent") == trained.get_attr("sent")
    assert [np.float32(a) for a in flown.get_attr("sent")[0]].count(np.float32(0.4)) == 12  # 4 × 3
