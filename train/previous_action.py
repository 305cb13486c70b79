"""The previous action in the observation: the rudder command the agent sent last.

The env's observation shows the rudder deflection (component 5), which lags the command by the
rudder's conversion time, and under domain randomisation every component may lag the state by
one step. A memoryless policy therefore cannot tell, at an episode's second step, whether the
vehicle has not yet answered its first command or it has not yet seen the answer. The command
it sent is its own output, known to any controller without delay or noise; with it (and the
last two observations, ``frame_stack: 2``) the policy can tell the two apart.

`PreviousAction` appends one column to each observation of a VecEnv: the action the agent sent
at the previous step, clipped to the action space [−1, 1], and 0 (the trim command) at an
episode's first step. Turned on by ``previous_action: true`` in a hyperparameter file
(`train.config`). The column's bounds [−1, 1] in the observation space mark it, so that
`train.policies.SB3Policy` knows to supply it at deployment from the actions it returned.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

ACTION_BOUND = 1.0
"""The previous-action column's bounds in the observation space, ±this (the action space's)."""


def sent_actions(actions: Any, n: int) -> np.ndarray:
    """(n, 1) float32: the first action component of each of n envs, clipped to ±`ACTION_BOUND`
    (the column `PreviousAction` appends, and `train.policies.SB3Policy` keeps at deployment)."""
    first = np.asarray(actions, dtype=np.float32).reshape(n, -1)[:, :1]
    return np.clip(first, -ACTION_BOUND, ACTION_BOUND)


def with_previous_action(space: spaces.Box) -> spaces.Box:
    """``space`` (one observation) with the previous-action column appended."""
    low = np.append(space.low, -ACTION_BOUND).astype(np.float32)
    high = np.append(space.high, ACTION_BOUND).astype(np.float32)
    return spaces.Box(low, high, dtype=np.float32)


class PreviousAction(VecEnvWrapper):
    """Observations of ``venv`` with the previous action of each env appended (see the module
    docstring). A terminal observation (``infos[i]["terminal_observation"]``) gets the last
    action of the episode it ends; the first observation of the next episode gets 0."""

    def __init__(self, venv: VecEnv) -> None:
        super().__init__(venv, observation_space=with_previous_action(venv.observation_space))
        self._previous = np.zeros((venv.num_envs, 1), dtype=np.float32)
        self._sent = np.zeros((venv.num_envs, 1), dtype=np.float32)

    def reset(self) -> np.ndarray:
        obs = self.venv.reset()
        self._previous[:] = 0.0
        return np.concatenate([obs, self._previous], axis=1)

    def step_async(self, actions: np.ndarray) -> None:
        self._sent = sent_actions(actions, self.num_envs)
        self.venv.step_async(actions)

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        self._previous = self._sent.copy()
        for i in np.flatnonzero(dones):
            if "terminal_observation" in infos[i]:
                infos[i]["terminal_observation"] = np.concatenate(
                    [infos[i]["terminal_observation"], self._sent[i]]).astype(np.float32)
            self._previous[i] = 0.0  # the next episode's first step
        return np.concatenate([obs, self._previous], axis=1), rewards, dones, infos
