"""Present a Gymnasium ``VectorEnv`` as a stable-baselines3 ``VecEnv``."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import (
    VecEnv,
    VecEnvIndices,
    VecEnvObs,
    VecEnvStepReturn,
)


class GymnasiumVecEnvAdapter(VecEnv):
    """A Gymnasium vector env with next-step autoreset, seen by stable-baselines3 as a VecEnv.

    SB3 expects same-step autoreset: when an episode ends, ``step`` returns the next episode's
    first observation, with the last one in ``infos[i]["terminal_observation"]`` and
    ``infos[i]["TimeLimit.truncated"]`` telling truncation from termination. The adapter gets
    that by resetting the finished vehicles at once with ``options={"reset_mask": done}``
    (which Gymnasium's own vector envs and ``SupercavDepthVectorEnv`` support), so the vector
    env's pending next-step autoreset never fires.

    SB3 reads nothing else from infos, so the per-step infos are empty dicts but for those
    keys (the batched infos of the vector env are in ``self.last_infos``). Wrap it in
    ``VecMonitor`` for episode statistics, like any VecEnv.
    """

    def __init__(self, vector_env: gym.vector.VectorEnv) -> None:
        mode = vector_env.metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP)
        if mode != AutoresetMode.NEXT_STEP:
            raise ValueError(
                f"vector_env must use next-step autoreset, got metadata['autoreset_mode'] = {mode}")
        self.venv = vector_env
        super().__init__(vector_env.num_envs, vector_env.single_observation_space,
                         vector_env.single_action_space)
        self._actions: np.ndarray | None = None
        self.last_infos: dict[str, Any] = {}

    def reset(self) -> VecEnvObs:
        seed = None if self._seeds[0] is None else list(self._seeds)
        options = self._options[0] or None
        obs, self.last_infos = self.venv.reset(seed=seed, options=options)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions).reshape((self.num_envs, *self.action_space.shape))

    def step_wait(self) -> VecEnvStepReturn:
        obs, rewards, terminated, truncated, self.last_infos = self.venv.step(self._actions)
        dones = terminated | truncated
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if dones.any():
            rows = np.flatnonzero(dones)
            for i in rows:
                infos[i]["terminal_observation"] = obs[i].copy()
                infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            fresh, _ = self.venv.reset(options={"reset_mask": dones})
            obs = obs.copy()
            obs[rows] = fresh[rows]
        return obs, np.asarray(rewards, dtype=np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """The vector env's attribute for each env; one of its ``PER_VEHICLE`` attributes (a
        value per vehicle, e.g. ``true_params``) gives each env its own, as a DummyVecEnv would."""
        value = getattr(self.venv.unwrapped, attr_name)
        if attr_name in getattr(self.venv.unwrapped, "PER_VEHICLE", ()):
            return [value[i] for i in self._get_indices(indices)]
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        setattr(self.venv.unwrapped, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None,
                   **method_kwargs: Any) -> list[Any]:
        result = getattr(self.venv.unwrapped, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None
                       ) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None for _ in range(self.num_envs)]
