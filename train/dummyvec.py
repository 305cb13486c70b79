"""`FreshInfoDummyVecEnv`: SB3's DummyVecEnv without the per-step deep copy of the infos."""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import DummyVecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn
from stable_baselines3.common.vec_env.util import dict_to_obs


class FreshInfoDummyVecEnv(DummyVecEnv):
    """A DummyVecEnv whose ``step_wait`` returns a new list of the envs' own info dicts
    instead of ``copy.deepcopy`` of them, and copies the observation buffer with
    ``ndarray.copy`` instead of ``copy.deepcopy``: the same values, about 20 µs less per env
    step for SupercavDepth-v0 (a quarter of the VecEnv's step; 5 % of the PPO recipe of 8 envs
    where it was measured).

    SB3 deep-copies so that an env that reuses or later mutates its info dict (or an object
    in it) cannot change infos already handed out. `SupercavDepthEnv` builds a fresh info
    dict, with a fresh nested ``reward_terms`` dict and otherwise floats, str and None, at
    every step and reset, and keeps no reference to it; the wrappers add only fresh objects
    (Monitor's ``episode`` dict) and the ``terminal_observation`` array is the env's fresh
    observation of that step. Nothing the VecEnv keeps (``buf_infos`` is overwritten entry
    by entry at the next step, before it is read) aliases a later info. So a shallow copy of
    the list gives the consumers (VecNormalize, the algorithm, the callbacks) exactly what
    the deep copy did. Only for envs that hand out fresh infos, like this project's.

    ``step_wait`` is SB3 2.x's `DummyVecEnv.step_wait` with only the return changed.
    """

    def step_wait(self) -> VecEnvStepReturn:
        for env_idx in range(self.num_envs):
            obs, self.buf_rews[env_idx], terminated, truncated, self.buf_infos[env_idx] = \
                self.envs[env_idx].step(self.actions[env_idx])
            self.buf_dones[env_idx] = terminated or truncated
            self.buf_infos[env_idx]["TimeLimit.truncated"] = truncated and not terminated
            if self.buf_dones[env_idx]:
                self.buf_infos[env_idx]["terminal_observation"] = obs
                obs, self.reset_infos[env_idx] = self.envs[env_idx].reset()
            self._save_obs(env_idx, obs)
        infos: list[dict[str, Any]] = list(self.buf_infos)
        return self._obs_from_buf(), np.copy(self.buf_rews), np.copy(self.buf_dones), infos

    def _obs_from_buf(self) -> VecEnvObs:
        return dict_to_obs(self.observation_space, {k: v.copy() for k, v in self.buf_obs.items()})
