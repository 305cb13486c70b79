"""A privileged critic: the value function sees the episode's vehicle, the policy does not.

An asymmetric actor-critic (Pinto et al., "Asymmetric Actor Critic for Image-Based Robot
Learning", RSS 2018). Under domain randomisation the return of a state depends on the vehicle
drawn, which the observation does not show; a critic that is told the vehicle fits the return
better, so the advantages that train the policy are less noisy. The policy itself sees only the
env's observation, and it alone flies: at deployment the privileged inputs are zeros that it
never reads (`train.policies.SB3Policy` adds them).

`PrivilegedObservation` appends to each observation what the episode drew (`privileged_features`,
read through ``get_attr`` from the env's ``true_params``, ``true_observation_delay`` and
``true_observation_noise``); `PrivilegedCriticPolicy` is SB3's ``ActorCriticPolicy`` whose actor's
features extractor zeroes those columns, and `PrivilegedCriticSACPolicy` the same for SAC's
actor (its twin Q-networks see everything). Turned on by ``privileged_critic: true`` in a
hyperparameter file (`train.config`); `policy_class` names the policy for an algorithm.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import FlattenExtractor
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper
from stable_baselines3.sac.policies import Actor, SACPolicy

from supercav_env.params import HYDRODYNAMIC_FIELDS, VehicleParams
from supercav_env.task import OBSERVATION_NAMES

RELATIVE_FIELDS = HYDRODYNAMIC_FIELDS + ("inertia", "mass", "speed", "rudder_conversion_time")
"""Vehicle parameters the critic sees, each as 5 · (drawn / nominal − 1)."""
PRIVILEGED_NAMES = RELATIVE_FIELDS + ("weight_rate", "observation_delay", "observation_noise")
"""The privileged columns, in order: `RELATIVE_FIELDS`, then 5 · (k_G / nominal k_G − 1) of the
first weight-ramp segment, the observation delay in steps and 100 × the noise std (scaled
units); each of order one over the default randomisation ranges."""
N_PRIVILEGED = len(PRIVILEGED_NAMES)
N_OBS = len(OBSERVATION_NAMES)


def privileged_features(params: list[VehicleParams], nominal: VehicleParams,
                        delay: list[int], noise: list[float]) -> np.ndarray:
    """(N, `N_PRIVILEGED`) float32 columns of `PRIVILEGED_NAMES` for N episodes."""
    rows = [[5.0 * (getattr(p, f) / getattr(nominal, f) - 1.0) for f in RELATIVE_FIELDS]
            + [5.0 * (p.weight_ramp[0][1] / nominal.weight_ramp[0][1] - 1.0)]
            for p in params]
    return np.concatenate([np.asarray(rows, dtype=np.float64).reshape(len(params), -1),
                           np.asarray(delay, dtype=np.float64)[:, None],
                           100.0 * np.asarray(noise, dtype=np.float64)[:, None]],
                          axis=1).astype(np.float32)


class PrivilegedObservation(VecEnvWrapper):
    """Observations of ``venv`` with `privileged_features` of each env's episode appended.

    The features change only where an episode starts, so they are read again only for the
    envs a step reset. A terminal observation (``infos[i]["terminal_observation"]``) gets the
    features of the episode it ends.
    """

    def __init__(self, venv: VecEnv) -> None:
        low = np.concatenate([np.broadcast_to(venv.observation_space.low, (N_OBS,)),
                              np.full(N_PRIVILEGED, -np.inf)]).astype(np.float32)
        super().__init__(venv, observation_space=spaces.Box(low, -low, dtype=np.float32))
        self.nominal = venv.get_attr("params", [0])[0]
        self._features = np.zeros((venv.num_envs, N_PRIVILEGED), dtype=np.float32)

    def _read(self, rows: list[int]) -> None:
        self._features[rows] = privileged_features(
            self.venv.get_attr("true_params", rows), self.nominal,
            self.venv.get_attr("true_observation_delay", rows),
            self.venv.get_attr("true_observation_noise", rows))

    def reset(self) -> np.ndarray:
        obs = self.venv.reset()
        self._read(list(range(self.num_envs)))
        return np.concatenate([obs, self._features], axis=1)

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        rows = [int(i) for i in np.flatnonzero(dones)]
        for i in rows:
            if "terminal_observation" in infos[i]:
                infos[i]["terminal_observation"] = np.concatenate(
                    [infos[i]["terminal_observation"], self._features[i]])
        if rows:
            self._read(rows)
        return np.concatenate([obs, self._features], axis=1), rewards, dones, infos


class ActorInputs(FlattenExtractor):
    """The flattened observation with every column from ``actor_inputs`` on set to zero."""

    def __init__(self, observation_space: spaces.Space, actor_inputs: int = N_OBS) -> None:
        super().__init__(observation_space)
        self.actor_inputs = actor_inputs

    def forward(self, observations: Any) -> Any:
        x = super().forward(observations).clone()
        x[:, self.actor_inputs:] = 0.0
        return x


class PrivilegedCriticPolicy(ActorCriticPolicy):
    """SB3's ``ActorCriticPolicy`` with separate features extractors, the actor's blind to the
    observation's columns from ``actor_inputs`` on (the privileged ones): the action depends
    on the first ``actor_inputs`` columns only, the value on all of them."""

    def __init__(self, *args: Any, actor_inputs: int = N_OBS, **kwargs: Any) -> None:
        if kwargs.get("share_features_extractor"):
            raise ValueError("PrivilegedCriticPolicy needs share_features_extractor=False (the "
                             "actor's extractor is its own)")
        kwargs["share_features_extractor"] = False
        self.actor_inputs = int(actor_inputs)
        super().__init__(*args, **kwargs)
        self.pi_features_extractor = ActorInputs(self.observation_space, self.actor_inputs)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data["actor_inputs"] = self.actor_inputs
        return data


class PrivilegedCriticSACPolicy(SACPolicy):
    """SB3's ``SACPolicy`` (separate features extractors, as by default) whose actor is blind to
    the observation's columns from ``actor_inputs`` on; the Q-networks see all of them."""

    def __init__(self, *args: Any, actor_inputs: int = N_OBS, **kwargs: Any) -> None:
        if kwargs.get("share_features_extractor"):
            raise ValueError("PrivilegedCriticSACPolicy needs share_features_extractor=False (the "
                             "actor's extractor is its own)")
        self.actor_inputs = int(actor_inputs)
        super().__init__(*args, **kwargs)

    def make_actor(self, features_extractor: Any = None) -> Actor:
        return super().make_actor(ActorInputs(self.observation_space, self.actor_inputs))

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data["actor_inputs"] = self.actor_inputs
        return data


def policy_class(algo: str) -> type:
    """The privileged-critic policy of ``algo`` ("ppo" or "sac")."""
    classes = {"ppo": PrivilegedCriticPolicy, "sac": PrivilegedCriticSACPolicy}
    if algo not in classes:
        raise ValueError(f"algo must be one of {sorted(classes)}, got {algo!r}")
    return classes[algo]
