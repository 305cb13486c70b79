"""`OpeningLimit`: any controller with its first commands of every episode held within a bound.

Where the randomised scenario delays the observation by one control period, a controller's first
two observations of an episode both show the start, and the third shows one period of the
vehicle's answer, too little to tell a vehicle whose rudder makes much more α than the nominal
one from the others. The first three commands are therefore chosen blind to that gain; a bold
opening (a large start met by two or three commands of 0.6 to 0.8 of the rudder's authority)
that the nominal vehicle flies well takes such a vehicle past the α-limit at step 3 to 5.
`OpeningLimit` clips those commands to ±``bound`` of the authority (about the trim rudder k_0)
and passes every later one through unchanged. It needs no knowledge of the vehicle, only the
count of steps since the episode began, which it keeps as part of the ``state``.

    from baselines import OpeningLimit
    limited = OpeningLimit(policy, steps=3, bound=0.4)
    action, state = limited.predict(obs, state=None, episode_start=True)
    action, state = limited.predict(obs, state=state)   # pass the state back at every step
"""

from __future__ import annotations

from typing import Any

import numpy as np


def clip_opening(actions: Any, steps_taken: np.ndarray, steps: int, bound: float) -> np.ndarray:
    """A copy of ``actions`` (N rows, or one row when N is 1) with the rows whose episode has run
    fewer than ``steps`` steps (``steps_taken``, shape (N,)) clipped to [−``bound``, ``bound``]."""
    actions = np.array(actions, copy=True)
    rows = actions.reshape(len(steps_taken), -1)
    early = steps_taken < steps
    rows[early] = np.clip(rows[early], -bound, bound)
    return actions


class OpeningLimit:
    """``policy`` (anything with the stable-baselines3 ``predict`` contract and actions in
    [−1, 1]) with its first ``steps`` actions of every episode clipped to [−``bound``, ``bound``].

    Args:
        policy: the controller or agent to limit.
        steps: how many commands of each episode are limited, an int ≥ 0 (0: none).
        bound: the limit, a fraction of the rudder's authority in (0, 1].

    ``predict``'s ``state`` is ``(steps_taken, policy_state)``: the (N,) count of steps each row's
    episode has run, and whatever ``policy`` returned as its own state. A row's count restarts
    where ``episode_start`` is true, or everywhere when ``state`` is None.
    """

    def __init__(self, policy: Any, steps: int, bound: float) -> None:
        if not callable(getattr(policy, "predict", None)):
            raise TypeError(f"policy must have a predict method, got {type(policy).__name__}")
        self.policy = policy
        self.steps, self.bound = self.check(steps, bound)

    @staticmethod
    def check(steps: Any, bound: Any) -> tuple[int, float]:
        """``(steps, bound)`` as an int and a float, or ValueError naming the one out of range."""
        if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 0:
            raise ValueError(f"steps must be an int >= 0, got {steps!r}")
        if isinstance(bound, bool) or not isinstance(bound, (int, float, np.floating)) \
                or not 0.0 < float(bound) <= 1.0:
            raise ValueError(f"bound must be a number in (0, 1], got {bound!r}")
        return int(steps), float(bound)

    @property
    def name(self) -> str:
        return str(getattr(self.policy, "name", type(self.policy).__name__))

    @name.setter
    def name(self, value: str) -> None:
        self.policy.name = value

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, tuple[np.ndarray, Any]]:
        """``policy.predict``'s actions, the first ``steps`` of each episode clipped to ±``bound``;
        returns (actions of ``policy``'s shape and dtype, ``(steps_taken, policy_state)``)."""
        n = 1 if np.ndim(observation) == 1 else len(observation)
        if state is None:
            taken, inner = np.zeros(n, dtype=np.int64), None
        else:
            if not (isinstance(state, tuple) and len(state) == 2):
                raise ValueError(f"state must be the (steps_taken, policy_state) pair predict "
                                 f"returned, got {type(state).__name__}")
            taken, inner = np.asarray(state[0], dtype=np.int64), state[1]
            if taken.shape != (n,):
                raise ValueError(f"state's steps_taken must have shape ({n},) to match the batch "
                                 f"of observations, got shape {taken.shape}")
        if episode_start is not None:
            start = np.asarray(episode_start, dtype=bool).reshape(-1)
            if start.shape != (n,):
                raise ValueError(f"episode_start must have shape ({n},) to match the batch of "
                                 f"observations, got shape {np.shape(episode_start)}")
            taken = np.where(start, 0, taken)
        actions, inner = self.policy.predict(observation, state=inner,
                                             episode_start=episode_start,
                                             deterministic=deterministic)
        return clip_opening(actions, taken, self.steps, self.bound), (taken + 1, inner)

    def __repr__(self) -> str:
        return f"OpeningLimit({self.policy!r}, steps={self.steps}, bound={self.bound})"
