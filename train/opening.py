"""The opening limit in training: a VecEnv whose envs take their first commands of every episode
within a bound.

``opening_limit: {steps: K, bound: b}`` in a hyperparameter file (`train.config`) makes the agent
fly with its first K commands of every episode clipped to ±b of the rudder's authority
(`baselines.OpeningLimit`, applied by `train.load_policy`). `OpeningLimitVecEnv` applies the same
clip to the training envs and the EvalCallback's, so that the agent learns the episodes it will
fly: what the clip takes from its opening, the commands after it can make up for. The policy's
own action (its log-probability, PPO's ratio, the previous action of `train.previous_action`)
stays the unclipped one, as at deployment, where the clip is outside the agent.

``flight_steps: F`` beside them (F ≥ K) makes the agent fly with F commands clipped while the
training envs clip K: the commands from K + 1 to F, which the policy learned to make bold to
catch up on its limited opening, are held to the bound too when it flies.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from baselines.opening import OpeningLimit, clip_opening


class OpeningLimitVecEnv(VecEnvWrapper):
    """``venv`` with each env's first ``steps`` actions of every episode clipped to ±``bound``
    (`baselines.opening.clip_opening`); an env's count restarts at ``reset`` and where its episode
    ends (the VecEnv has already reset it)."""

    def __init__(self, venv: VecEnv, steps: int, bound: float) -> None:
        super().__init__(venv)
        self.steps, self.bound = OpeningLimit.check(steps, bound)
        self._taken = np.zeros(venv.num_envs, dtype=np.int64)

    def reset(self) -> Any:
        self._taken[:] = 0
        return self.venv.reset()

    def step_async(self, actions: np.ndarray) -> None:
        self.venv.step_async(clip_opening(actions, self._taken, self.steps, self.bound))

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        self._taken += 1
        self._taken[np.asarray(dones, dtype=bool)] = 0
        return obs, rewards, dones, infos
