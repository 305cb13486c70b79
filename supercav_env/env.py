"""SupercavDepth-v0: hold the depth of a supercavitating vehicle with its head rudder."""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import dynamics, kernels
from .dynamics import N_STATE, Plant
from .params import (
    CONTROL_PERIOD,
    EPISODE_TIME,
    MAX_EPISODE_STEPS,
    OBSERVATION_BOUND,
    SCENARIOS,
    TARGET_DEPTH,
    RandomizationRanges,
    RewardWeights,
    StartDistribution,
    VehicleParams,
    scenario_params,
)
from .task import N_INFO_ROWS, OBSERVATION_NAMES, Task, steps_for

STATE_OPTION_KEYS = ("depth", "theta", "alpha", "omega", "rudder")

# Rows of the single env's work column, flags and codes (`kernels.step_one`).
_INTEGRAL, _PREV_ACTION, _STEPS, _TARGET = (
    kernels.ONE_INTEGRAL, kernels.ONE_PREV_ACTION, kernels.ONE_STEPS, kernels.ONE_TARGET)
_RATE, _ACTION, _REWARD, _INFO = (
    kernels.ONE_RATE, kernels.ONE_ACTION, kernels.ONE_REWARD, kernels.ONE_INFO)
_TRUNCATED, _CAUSE = kernels.ONE_TRUNCATED, kernels.ONE_CAUSE
_END = _INFO + N_INFO_ROWS  # the rows a step reads back


def _target_schedule(value: Any) -> tuple[tuple[float, float], ...] | None:
    """None for a number; the validated ((time s, depth m), ...) pairs for a schedule."""
    if isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool):
        return None
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
        raise TypeError(f"target_depth must be a number (m) or a sequence of (time s, depth m) "
                        f"pairs, got {value!r}")
    try:
        pairs = tuple((float(t), float(h)) for t, h in value)
    except (TypeError, ValueError):
        raise TypeError(f"target_depth schedule must hold (time s, depth m) pairs, got {value!r}"
                        ) from None
    if not pairs or pairs[0][0] != 0.0:
        raise ValueError(f"target_depth schedule must start at time 0 s, got {value!r}")
    times = [t for t, _ in pairs]
    if any(b <= a for a, b in zip(times, times[1:])) or not all(map(math.isfinite, times)):
        raise ValueError(f"target_depth schedule times must be finite and increasing, got {times}")
    for _, depth in pairs:
        if not (math.isfinite(depth) and depth > 0):
            raise ValueError(f"target_depth schedule depths must be finite and > 0 m, got {depth!r}")
    return pairs


def _positive(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise TypeError(f"{name} must be a number, got {value!r}")
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return float(value)


class SupercavDepthEnv(gym.Env[np.ndarray, np.ndarray]):
    """
    ## Description

    Depth control of a supercavitating underwater vehicle in the pitch plane, after "Studies on
    Fixed-depth Control of Supercavitating Vehicles" (Acta Automatica Sinica 2010), eqs. (3)-(13).
    The vehicle cruises at 200 m/s inside its cavity; fuel burns, so the weight G falls (eqs.
    22-24) and the vehicle drifts upward unless the controller integrates. The head rudder (the
    cavitator) is the only control, through a servo with the paper's 20 ms conversion time. The
    angle of attack must stay within ±α_S (1.5°): beyond it the fins leave the flow and the
    vehicle turns statically unstable (eq. 12). The task: hold 2 m depth for the paper's 4 s.

    The physics is in `supercav_env.dynamics` (SI units) and `docs/model.md`.

    ## Action Space

    `Box(-1, 1, (1,), float32)`: the head-rudder command about the nominal trim,
    k_c = k_0 + a · k_auth (k_0 = 3.633° by eq. 15, k_auth = 5°), held for one control period.
    Positive is nose-up. Finite actions outside [-1, 1] are clipped; NaN, inf or a shape other
    than (1,) or () raise `ValueError`.

    ## Observation Space

    `Box(-10, 10, (7,), float32)`; physical = scale · obs + offset (`decode_observation`).
    Each component is clipped to ±10, which the default scales reach only where an episode ends:

    | Num | Name                 | Physical quantity                       | Unit  | Scale | Offset |
    |-----|----------------------|-----------------------------------------|-------|-------|--------|
    | 0   | depth_error          | h − h_c, depth below target              | m     | 0.5   | 0      |
    | 1   | depth_rate           | ḣ = −vΘ                                  | m/s   | 1     | 0      |
    | 2   | theta                | θ, pitch attitude                        | rad   | α_S   | 0      |
    | 3   | alpha                | α, angle of attack                       | rad   | α_S   | 0      |
    | 4   | omega                | ω_z, pitch rate                          | rad/s | 0.5   | 0      |
    | 5   | rudder               | k, head-rudder deflection                | rad   | k_auth| k_0    |
    | 6   | depth_error_integral | ∫(h − h_c) dt, clipped to ±5 m·s         | m·s   | 1     | 0      |

    Scales and offsets are those of the nominal `params`. `observation_noise` adds Gaussian noise
    of that standard deviation to each scaled component (the physics is unaffected).

    ## Domain randomisation

    Off by default. `domain_randomization=True` (or a dict overriding fields of
    `supercav_env.params.RandomizationRanges`) draws at every reset, from `self.np_random`: each
    hydrodynamic coefficient ±15 %, mass ±5 %, J_z ±15 %, k_G ±50 %, speed ±5 %, rudder
    conversion time ±50 %, an observation-noise std U(0, 0.01) and an observation delay of 0 or
    1 steps; the start is 1.5 × wider and about the drawn vehicle's own trim. The episode's
    vehicle is `env.unwrapped.true_params`, its noise std `true_observation_noise` and its delay
    `true_observation_delay`; `params`, the observation scaling, the action's
    k_0 and the reward stay nominal (a controller knows only the nominal vehicle).

    ## Rewards

    With r = Δt / 20 ms, e = h − h_c, a the action and α̂ the largest |α| within the step:

        depth       = −(min((e / 0.5 m)², 4) + w_L · min(|e| / 0.5 m, 2)) · r
        alpha       = −clip((α̂/α_S − 0.6) / 0.4, 0, 1)² · r
        rudder_rate = −0.01 · (a − a_prev)² · r
        termination = −(steps left + 1) · (4 + 2 w_L + 1 + 0.04) · r · w_T    on termination only

    The reward is their sum; `info["reward_terms"]` holds each. The termination penalty is the
    worst cost of every remaining step (times `termination_weight` w_T, 1 by default), so
    ending an episode early never pays. The linear depth term (`depth_linear` w_L, 0 by
    default) keeps a slope at the target, where the square's vanishes. Weights:
    `supercav_env.params.RewardWeights`.

    ## Starting State

    Trim at the target depth (α = θ = α_0 = 0.537° by eq. 14, ω = 0, rudder k_0), perturbed by
    uniform draws: depth ±0.3 m, α ±0.1° with a level flight path (θ moves with α), ω
    ±0.02 rad/s. `reset(options={"state": {...}})` sets any of `depth` (m), `theta`, `alpha`
    (rad), `omega` (rad/s), `rudder` (rad) exactly; omitted keys take their trim values, so
    `options={"state": {}}` starts exactly in trim. A start with |α| > α_S is refused
    (ValueError) while `terminate_on_alpha_limit` is True: the episode would be over before its
    first step; with it False such a start is allowed.

    ## Episode End

    1. Termination "alpha_limit": |α| > α_S at any 1 ms sample of a step (if
       `terminate_on_alpha_limit`, default True).
    2. Termination "broach": the depth of the centre of gravity falls below the body radius.
    3. Termination "depth_limit": the depth leaves target ± 5 m.
    4. Truncation: at the first control instant at or after `episode_time` (default 4 s).

    `info["termination"]` is the integer code of the cause: 0 while running and at truncation,
    else its index in `supercav_env.TERMINATION_CAUSES` ("none", "alpha_limit", "broach",
    "depth_limit"); `supercav_env.termination_name(code)` decodes it. Every info is a number
    (or a dict of numbers), so vector envs batch them into fixed-dtype arrays that tensor-based
    RL libraries read as they are.

    ## Arguments

    ```python
    >>> import gymnasium as gym
    >>> import supercav_env
    >>> env = gym.make("SupercavDepth-v0")
    >>> obs, info = env.reset(seed=0)
    >>> obs.shape, obs.dtype
    ((7,), dtype('float32'))

    ```

    | Parameter                  | Type          | Default          | Description                     |
    |----------------------------|---------------|------------------|---------------------------------|
    | `params`                   | VehicleParams | `VehicleParams()`| the vehicle (docs/model.md §4)       |
    | `scenario`                 | str           | `"nominal"`      | "nominal", "booster" or "paper" |
    | `control_period`           | float, s      | 0.02 (paper 0.24)| zero-order-hold period          |
    | `episode_time`             | float, s      | 4.0              | truncation (≤ 10⁶ periods)      |
    | `target_depth`             | float, m, or schedule | 2.0      | depth to hold, or ((t s, h m), ...) |
    | `terminate_on_alpha_limit` | bool          | True             | end at |α| > α_S                |
    | `observation_noise`        | float         | 0.0              | std of noise on scaled obs      |
    | `start`                    | StartDistribution or dict | defaults | start perturbation ranges |
    | `reward_weights`           | RewardWeights or dict | defaults | reward weights                  |
    | `domain_randomization`     | bool or dict  | False            | per-episode vehicle draws       |
    | `render_mode`              | str or None   | None             | "rgb_array" or "human" (below)  |

    Info (a fresh dict every step, SI units): depth, depth_error, alpha, alpha_peak, theta,
    omega, rudder, rudder_command, weight, speed, time, termination, reward_terms.

    ## Rendering

    `render_mode="rgb_array"`: `render()` returns a (400, 600, 3) uint8 frame (pure numpy, no
    display needed): the vehicle at its pitch in its cavity, the head-rudder deflection, the
    water surface and target depth, the depth trace of the episode so far, and α against ±α_S
    (red above 0.8 α_S); see `supercav_env.render`. `render_mode="human"` shows the frames in a
    pygame window at `metadata["render_fps"]` (= 1 / control period) from `reset` and `step`; it
    needs pygame and a display (a clear error at construction otherwise). With
    `render_mode=None`, `render()` warns and returns None, as Gymnasium's own environments do.
    Rendering reads the state only: an episode is bitwise the same with or without it.

    ## Vectorized environment

    `gym.make_vec("SupercavDepth-v0", num_envs=N)` returns the native
    `supercav_env.SupercavDepthVectorEnv`: the same physics core batched over a (7, N) state,
    next-step autoreset, the same arguments and (batched) infos, per-vehicle seeding that
    reproduces N single envs seeded s + i. `vectorization_mode="sync"` or `"async"` also work.

    ```python
    >>> envs = gym.make_vec("SupercavDepth-v0", num_envs=4)
    >>> envs.reset(seed=0)[0].shape
    (4, 7)

    ```

    ## Version History

    * v0: initial version.
    """

    metadata = {"render_modes": ["human", "rgb_array"],
                "render_fps": int(round(1.0 / CONTROL_PERIOD))}

    def __init__(
        self,
        params: VehicleParams | None = None,
        scenario: str = "nominal",
        control_period: float | None = None,
        episode_time: float = EPISODE_TIME,
        target_depth: float | Sequence[tuple[float, float]] = TARGET_DEPTH,
        terminate_on_alpha_limit: bool = True,
        observation_noise: float = 0.0,
        start: StartDistribution | None = None,
        reward_weights: RewardWeights | None = None,
        domain_randomization: bool | dict[str, float] | RandomizationRanges = False,
        render_mode: str | None = None,
    ) -> None:
        if params is None:
            params = VehicleParams()
        if not isinstance(params, VehicleParams):
            raise TypeError(f"params must be a VehicleParams, got {type(params).__name__}")
        if not isinstance(scenario, str):
            raise TypeError(f"scenario must be a str, one of {SCENARIOS}, got {scenario!r}")
        params, default_period = scenario_params(scenario, params)
        period = default_period if control_period is None else _positive(
            "control_period", control_period)
        episode_time = _positive("episode_time", episode_time)
        n_steps = steps_for(episode_time, period)
        if n_steps > MAX_EPISODE_STEPS:
            raise ValueError(
                f"control_period {period!r} s and episode_time {episode_time!r} s give {n_steps} "
                f"steps per episode; at most MAX_EPISODE_STEPS = {MAX_EPISODE_STEPS} are allowed "
                f"(control_period >= {episode_time / MAX_EPISODE_STEPS:.3g} s)")
        schedule = _target_schedule(target_depth)
        target_depth = schedule[0][1] if schedule else _positive("target_depth", target_depth)
        if not isinstance(terminate_on_alpha_limit, (bool, np.bool_)):
            raise TypeError(
                f"terminate_on_alpha_limit must be a bool, got {terminate_on_alpha_limit!r}")
        if isinstance(observation_noise, bool) or not isinstance(
                observation_noise, (int, float, np.floating, np.integer)):
            raise TypeError(f"observation_noise must be a number, got {observation_noise!r}")
        if not (math.isfinite(observation_noise) and observation_noise >= 0):
            raise ValueError(f"observation_noise must be finite and >= 0, got {observation_noise!r}")
        if start is None:
            start = StartDistribution()
        elif isinstance(start, Mapping):  # e.g. from a YAML file (rl-zoo3 env_kwargs)
            start = StartDistribution(**start)
        if not isinstance(start, StartDistribution):
            raise TypeError(f"start must be a StartDistribution, got {type(start).__name__}")
        if reward_weights is None:
            reward_weights = RewardWeights()
        elif isinstance(reward_weights, Mapping):  # e.g. from a YAML file (rl-zoo3 env_kwargs)
            reward_weights = RewardWeights(**reward_weights)
        if not isinstance(reward_weights, RewardWeights):
            raise TypeError(
                f"reward_weights must be a RewardWeights, got {type(reward_weights).__name__}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode must be one of {self.metadata['render_modes'] + [None]}, "
                f"got {render_mode!r}")

        self.randomization = RandomizationRanges.from_argument(domain_randomization)
        self.params = params
        self.true_params = params
        self.scenario = scenario
        self.control_period = period
        self.episode_time = episode_time
        self.target_depth = target_depth  # at t = 0 (the start); see target_schedule
        self.target_schedule = schedule
        self._target = target_depth  # the target now, m
        self.terminate_on_alpha_limit = bool(terminate_on_alpha_limit)
        self.observation_noise = float(observation_noise)
        self.start = start
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": 1.0 / period}
        self.plant = Plant(params, period)
        self.task = Task(params, period, target_depth, n_steps,
                         reward_weights, self.terminate_on_alpha_limit, schedule)
        self._renderer = None  # supercav_env.render.SupercavRenderer when rendering
        if render_mode is not None:
            from .render import SupercavRenderer  # numpy only; imported only when rendering
            self._renderer = SupercavRenderer.from_env(self)

        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self.observation_space = spaces.Box(
            -OBSERVATION_BOUND, OBSERVATION_BOUND, shape=(len(OBSERVATION_NAMES),),
            dtype=np.float32)

        self._nominal_plant = self.plant
        self._noise = self.observation_noise  # this episode's noise std (scaled units)
        self._delayed: deque[np.ndarray] = deque(maxlen=1)  # observations not yet seen
        # A batch of one for the compiled core (`kernels.step_one`), as the vector env holds
        # N: one work column (rows kernels.ONE_*) whose views are the (N_STATE, 1) state in
        # dynamics.STATE_NAMES order and the (1,) arrays the kernels update in place.
        self._work = np.zeros((kernels.one_work_rows(N_INFO_ROWS), 1))
        self._started = False  # reset() called: the work column holds a state

    # The work column's rows as the kernels' arrays: views made on each use, so that a copy of
    # the env (copy.deepcopy, pickle) has views of its own column.
    @property
    def _state(self) -> np.ndarray | None:
        """(N_STATE, 1) state in dynamics.STATE_NAMES order, SI; None before the first reset."""
        return self._work[:N_STATE] if self._started else None

    @property
    def _integral(self) -> np.ndarray:
        return self._work[_INTEGRAL]  # (1,) ∫(h − h_c) dt, m·s

    @property
    def _prev_action(self) -> np.ndarray:
        return self._work[_PREV_ACTION]  # (1,)

    @property
    def _steps(self) -> np.ndarray:
        return self._work[_STEPS]  # (1,) steps so far, float64 as the kernels count

    @property
    def _target_now(self) -> np.ndarray:
        return self._work[_TARGET]  # (1,) the target depth now, m

    # --- helpers --------------------------------------------------------------------------------
    def decode_observation(self, observation: np.ndarray) -> dict[str, np.ndarray]:
        """Physical quantities (SI units) by name from a scaled observation (..., 7)."""
        return self.task.decode(observation)

    @property
    def true_observation_delay(self) -> int:
        """Steps the observation lags the state this episode (0 without domain randomisation);
        with `true_params` and `true_observation_noise`, what this episode drew."""
        return self._delayed.maxlen - 1

    @property
    def true_observation_noise(self) -> float:
        """Std of the observation noise this episode (scaled units): ``observation_noise`` plus
        what domain randomisation drew."""
        return float(self._noise)

    @property
    def state(self) -> np.ndarray:
        """Copy of the physical state as a (7,) array in the order of `dynamics.STATE_NAMES`."""
        if self._state is None:
            raise RuntimeError("call reset() before reading the state")
        return self._state[:, 0].copy()

    @property
    def time(self) -> float:
        """Time since launch, s."""
        return int(self._steps[0]) * self.control_period if self._state is not None else 0.0

    def _observation(self, obs: np.ndarray | None = None) -> np.ndarray:
        """The observation the agent sees: ``obs`` (N=1 row of the task's, default the current
        state's) with this episode's noise and delay."""
        if obs is None:  # Task.observe raises on a non-finite state, never clips it away
            obs = self.task.observe(self._state, self._integral, self._target_now)[0]
        if self._noise:
            obs = obs + self._noise * self.np_random.standard_normal(obs.shape)
            # np.clip's values, without its Python wrapper (a tenth of the step's time)
            obs = np.minimum(np.maximum(obs, -OBSERVATION_BOUND), OBSERVATION_BOUND
                             ).astype(np.float32)
        if self._delayed.maxlen == 1:
            return obs
        self._delayed.append(obs)
        return self._delayed[0].copy()

    def _info(self, command: float, alpha_peak: float, termination: int,
              reward_terms: dict[str, float]) -> dict[str, Any]:
        y, theta, alpha, omega, rudder, weight, speed = self._state[:, 0].tolist()
        return {
            "depth": -y,
            "depth_error": -y - self._target,
            "alpha": alpha,
            "alpha_peak": alpha_peak,
            "theta": theta,
            "omega": omega,
            "rudder": rudder,
            "rudder_command": command,
            "weight": weight,
            "speed": speed,
            "time": self.time,
            "termination": termination,
            "reward_terms": reward_terms,
        }

    # --- gymnasium API --------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        episode = draw_episode(self.task, self.start, self.randomization, self._nominal_plant,
                               self.observation_noise, self.np_random, options)
        self.plant, self.true_params = episode.plant, episode.plant.params
        self._noise = episode.noise
        self._delayed = deque(maxlen=episode.delay + 1)
        s = episode.start
        self._started = True
        self._state[:] = self.plant.initial_state(
            -s["depth"], s["theta"], s["alpha"], s["omega"], s["rudder"])
        self._target = self._target_now[0] = self.target_depth
        self._integral[0], self._steps[0] = 0.0, 0.0
        self._prev_action[0] = (s["rudder"] - self.task.k_0) / self.params.rudder_authority
        zero_terms = {"depth": 0.0, "alpha": 0.0, "rudder_rate": 0.0, "termination": 0.0}
        obs = self._observation()
        for _ in range(self._delayed.maxlen - 1):  # a delayed start sees its first state
            self._delayed.append(obs)
        info = self._info(s["rudder"], abs(s["alpha"]), 0, zero_terms)
        if self._renderer is not None:
            self._renderer.reset(info)
            if self.render_mode == "human":
                self.render()
        return obs, info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if not self._started:
            raise RuntimeError("call reset() before step()")
        if type(action) is np.ndarray and action.shape == (1,) and action.dtype.kind == "f":
            a = action.item()  # checked and clipped in the compiled step (or below)
        else:
            a = _action_value(action)
        task, plant, dt, work = self.task, self.plant, self.control_period, self._work
        steps = int(work[_STEPS, 0])
        time = steps * dt
        if self.target_schedule is not None:
            self._target = work[_TARGET, 0] = task.target_at_one((steps + 1) * dt)
        fast = plant.exact
        for end in plant.ramp.finite_ends_list:  # a ramp segment ends inside the step: RK4
            if time < end < time + dt:
                fast = False
        if fast:  # the vector env's one-call step on a batch of one, with no autoreset
            work[_ACTION, 0] = a
            work[_RATE, 0] = plant.ramp.rate_one(time)
            obs = np.empty((len(OBSERVATION_NAMES), 1), dtype=np.float32)
            code = kernels.step_one(work, obs, *plant.stacked_matrices, task.consts)
            if code < 0:
                if code == -1:
                    raise ValueError(f"action must be finite, got {a!r}")
                raise FloatingPointError(
                    f"the physics produced a non-finite state {work[:N_STATE, 0]}")
            obs = obs[:, 0]
        else:  # the general path (RK4 across a ramp segment's end, a rate-limited servo, ...)
            a = _action_value(a)
            act = np.array([a])
            cmd = task.command(act)
            state = work[:N_STATE]
            state[:], peaks = plant.step(state, cmd, np.array([time]))
            obs, rewards, _, truncs, causes, work[_INFO:_INFO + N_INFO_ROWS] = task.step(
                state, peaks, act, cmd, work[_PREV_ACTION], work[_INTEGRAL], work[_STEPS],
                work[_TARGET])
            obs = obs[0]
            work[_REWARD, 0], work[_CAUSE, 0], work[_TRUNCATED, 0] = rewards[0], causes[0], truncs[0]
        w = work[:_END, 0].tolist()
        y, theta, alpha, omega, rudder, weight, speed = w[:N_STATE]
        reward, cause, truncated = w[_REWARD], int(w[_CAUSE]), w[_TRUNCATED] != 0.0
        _, _, peak, command, _, r_depth, r_alpha, r_rate, r_end = w[_INFO:_END]
        terminated = cause > 0
        info = {
            "depth": -y, "depth_error": -y - self._target, "alpha": alpha, "alpha_peak": peak,
            "theta": theta, "omega": omega, "rudder": rudder, "rudder_command": command,
            "weight": weight, "speed": speed, "time": (steps + 1) * dt,
            "termination": cause,
            "reward_terms": {"depth": r_depth, "alpha": r_alpha, "rudder_rate": r_rate,
                             "termination": r_end},
        }
        if self._renderer is not None:
            self._renderer.record(info)
            if self.render_mode == "human":
                self.render()
        if self._noise or self._delayed.maxlen != 1:
            obs = self._observation(obs)
        return obs, reward, terminated, truncated, info

    def render(self) -> np.ndarray | None:
        """The current frame, (400, 600, 3) uint8, for render_mode "rgb_array"; for "human",
        show it in the window and return None; for None, warn and return None."""
        if self._renderer is None:
            gym.logger.warn(
                "You are calling render method without specifying any render mode. You can "
                "specify the render_mode at initialization, e.g. "
                'gym.make("SupercavDepth-v0", render_mode="rgb_array")')
            return None
        return self._renderer.render()

    def close(self) -> None:
        """Close the human window, if any."""
        if self._renderer is not None:
            self._renderer.close()
        super().close()


def _action_value(action: Any) -> float:
    """The action as a float clipped to [−1, 1]; NaN, inf or a wrong shape raise ValueError."""
    if type(action) is np.ndarray and action.shape == (1,):
        a = action.item()
    else:
        arr = np.asarray(action, dtype=np.float64)
        if arr.shape not in ((1,), ()):
            raise ValueError(
                f"action must have shape (1,) (or be a scalar), got shape {arr.shape}")
        a = float(arr.reshape(1)[0])
    if not math.isfinite(a):
        raise ValueError(f"action must be finite, got {a!r}")
    return min(max(a, -1.0), 1.0)


class Episode(NamedTuple):
    """What a reset draws for one vehicle (`draw_episode`)."""

    plant: Plant
    """The episode's vehicle: the nominal plant, or the drawn one under domain randomisation."""
    noise: float
    """Std of the observation noise this episode (scaled units)."""
    delay: int
    """Steps the observation lags the state."""
    start: dict[str, float]
    """The physical start (`start_state`)."""


def draw_episode(task: Task, start: StartDistribution,
                 randomization: RandomizationRanges | None, nominal_plant: Plant,
                 observation_noise: float, rng: np.random.Generator,
                 options: dict[str, Any] | None) -> Episode:
    """One vehicle's episode from ``rng``, as the single and the vector env draw it: under
    ``randomization`` its vehicle, extra noise and delay (`RandomizationRanges.draw`), then its
    start (`start_state`, about that vehicle's trim, in ranges ``randomization.start`` times
    ``start``'s), in that order."""
    if randomization is None:
        return Episode(nominal_plant, observation_noise, 0, start_state(task, start, rng, options))
    r = randomization
    params, extra_noise, delay = r.draw(task.params, rng)
    plant = Plant(params, nominal_plant.control_period)
    wider = StartDistribution(start.depth * r.start, start.alpha * r.start, start.omega * r.start)
    trim = tuple(float(x) for x in dynamics.trim(params))
    return Episode(plant, observation_noise + extra_noise, delay,
                   start_state(task, wider, rng, options, trim))


def start_state(task: Task, start: StartDistribution, rng: np.random.Generator,
                options: dict[str, Any] | None, trim: tuple[float, float] | None = None
                ) -> dict[str, float]:
    """The physical start of an episode (SI units, keys ``STATE_OPTION_KEYS``).

    ``options["state"]`` sets any of the keys exactly, the rest at their trim values at the
    target depth; without it the start is trim perturbed by ``start``'s uniform draws from
    ``rng`` (three draws: depth, α, ω, in that order). ``trim`` = (α_0, k_0) of the vehicle
    (default: the task's nominal trim). Bad options raise naming the key.
    """
    alpha_0, k_0 = (task.alpha_0, task.k_0) if trim is None else trim
    trim_state = {"depth": task.target_depth, "theta": alpha_0, "alpha": alpha_0,
                  "omega": 0.0, "rudder": k_0}
    if options is None:
        options = {}
    if not isinstance(options, dict):
        raise TypeError(f"options must be a dict or None, got {type(options).__name__}")
    unknown = set(options) - {"state"}
    if unknown:
        raise ValueError(f"unknown reset option(s) {sorted(unknown)}; allowed: ['state']")
    if "state" in options:
        given = options["state"]
        if not isinstance(given, dict):
            raise TypeError(f"options['state'] must be a dict, got {type(given).__name__}")
        bad = set(given) - set(STATE_OPTION_KEYS)
        if bad:
            raise ValueError(f"unknown options['state'] key(s) {sorted(bad)}; "
                             f"allowed: {list(STATE_OPTION_KEYS)}")
        out = dict(trim_state)
        for key, value in given.items():
            if isinstance(value, bool) or not isinstance(
                    value, (int, float, np.floating, np.integer)):
                raise TypeError(f"options['state']['{key}'] must be a number, got {value!r}")
            if not math.isfinite(value):
                raise ValueError(f"options['state']['{key}'] must be finite, got {value!r}")
            out[key] = float(value)
        if out["depth"] < 0:
            raise ValueError(f"options['state']['depth'] must be >= 0 m, got {out['depth']!r}")
        limit = task.params.alpha_limit
        if task.terminate_on_alpha_limit and abs(out["alpha"]) > limit:
            raise ValueError(
                f"options['state']['alpha'] must satisfy |alpha| <= alpha_S = {limit!r} rad "
                f"(the episode would start past the alpha-limit), got {out['alpha']!r}; "
                "make the env with terminate_on_alpha_limit=False to start beyond it")
        return out
    u = rng.uniform(-1.0, 1.0, size=3)
    alpha = alpha_0 + u[1] * start.alpha
    return {"depth": task.target_depth + u[0] * start.depth, "theta": alpha, "alpha": alpha,
            "omega": u[2] * start.omega, "rudder": k_0}
