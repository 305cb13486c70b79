"""SupercavDepthVectorEnv: N vehicles in one numpy batch, on the single env's physics core."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .dynamics import ALPHA, N_STATE, RUDDER, Y, weight
from .env import SupercavDepthEnv, draw_episode, start_state
from .kernels import StepMatrices, draw_starts, step_batch
from .params import OBSERVATION_BOUND, VehicleParams
from .task import (
    COMPUTED_INFOS,
    INFO_ROWS,
    N_INFO_ROWS,
    OBSERVATION_NAMES,
    REWARD_TERMS,
    STATE_INFOS,
)

_BLOCK = 64  # starts drawn ahead per vehicle (see _start_draws)
_PAD = 8  # idle vehicles appended when num_envs is a multiple of 512 (see __init__)
_INFO_LAYOUT = tuple((key, f"_{key}", key in STATE_INFOS,
                      STATE_INFOS[key] if key in STATE_INFOS else COMPUTED_INFOS.index(key))
                     for key in INFO_ROWS)  # (key, its mask's key, from the state?, its row there)
_TERM_LAYOUT = tuple((key, f"_{key}", len(COMPUTED_INFOS) + j)
                     for j, key in enumerate(REWARD_TERMS))  # (key, mask's key, info row)


def _read_only(x: np.ndarray) -> np.ndarray:
    """A read-only view of ``x``: the compiled step then sees the types of a single plant's
    `StepMatrices` (read-only), and compiles once for both."""
    view = x.view()
    view.setflags(write=False)
    return view


class SupercavDepthVectorEnv(VectorEnv):
    """``num_envs`` SupercavDepth-v0 vehicles advanced together as a (7, N) numpy batch.

    Same keyword arguments, spaces, rewards, episode ends and infos (batched, each key with its
    ``_key`` mask) as ``SupercavDepthEnv``, on the same ``dynamics.Plant`` and ``task.Task``.
    Autoreset is next-step (``metadata["autoreset_mode"]``): the step after an episode ends
    resets that vehicle and returns its first observation with reward 0.

    With ``domain_randomization`` each vehicle has its own plant (drawn at each of its resets,
    as a single env draws it) and steps alone in the same compiled call; its observation noise
    and delay are applied per vehicle after it.

    Seeding is per vehicle: ``reset(seed=s)`` gives vehicle i the random stream of a single
    env reset with seed s + i (a list of seeds sets each), so the batch reproduces N single
    envs under Gymnasium's ``SyncVectorEnv`` exactly, autoresets included.

    What a step returns is fresh and stays as returned: the observations are a (N, 7) view of
    a new (7, N) float32 array (the layout of Gymnasium's ``CartPoleVectorEnv``); the infos
    that are state rows (``alpha``, ``theta``, ``omega``, ``rudder``, ``weight``, ``speed``)
    are rows of one fresh copy of the new state, writable (torch.as_tensor and other array
    consumers take them without a warning) and never written by the env.

    ```python
    >>> import gymnasium as gym
    >>> import supercav_env
    >>> envs = gym.make_vec("SupercavDepth-v0", num_envs=3)
    >>> envs
    SupercavDepthVectorEnv(SupercavDepth-v0, num_envs=3)
    >>> obs, infos = envs.reset(seed=0)
    >>> obs.shape
    (3, 7)

    ```
    """

    metadata = {"render_modes": [], "render_fps": 50, "autoreset_mode": AutoresetMode.NEXT_STEP}
    # Also an attribute, as on Gymnasium's SyncVectorEnv and AsyncVectorEnv: libraries read it
    # there (TorchRL's GymWrapper), and fail on an AttributeError instead of naming the mode.
    autoreset_mode = AutoresetMode.NEXT_STEP

    def __init__(self, num_envs: int = 1, **kwargs: Any) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)):
            raise TypeError(f"num_envs must be an int, got {num_envs!r}")
        if num_envs < 1:
            raise ValueError(f"num_envs must be >= 1, got {num_envs!r}")
        single = SupercavDepthEnv(**kwargs)  # validates every argument, one place for it
        self.num_envs = int(num_envs)
        self.params, self.plant, self.task = single.params, single.plant, single.task
        self.randomization = single.randomization
        self.control_period = single.control_period
        self.target_depth = single.target_depth
        self.observation_noise = single.observation_noise
        self.start = single.start
        self.render_mode = single.render_mode
        self.metadata = {**self.metadata, "render_fps": single.metadata["render_fps"]}
        self.single_observation_space = single.observation_space
        self.single_action_space = single.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.decode_observation = single.decode_observation

        n = self.num_envs
        # The batch holds m >= n vehicles: when n is a multiple of 512, per-vehicle rows of
        # n float64 are a multiple of 4 KiB apart and every row of a step lands in the same
        # cache sets (a 2-3x slowdown of the step at n = 1024, 8192); _PAD idle vehicles,
        # always held and never shown, break that stride.
        m = n + _PAD if n % 512 == 0 else n
        self._m = m
        self._state: np.ndarray | None = None
        self._integral = np.zeros(m)
        self._prev_action = np.zeros(m)
        self._steps = np.zeros(m)  # steps so far, float64 (exact): the kernels convert nothing
        self._prev_done = np.zeros(m, dtype=bool)
        self._rngs: list[np.random.Generator] = []
        self._options: dict[str, Any] | None = None
        self._target_full = np.full(m, self.target_depth)
        self._target: np.ndarray | float = self.target_depth  # the target now, m
        self._buffer = np.empty((n, _BLOCK, 3))
        self._cursor = np.full(n, _BLOCK)
        # The default configuration steps in one compiled call (step_batch): one weight-ramp
        # segment (a constant k_G), the exact linear path, a constant target.
        self._fast = (self.plant.exact and self.plant.ramp.single
                      and self.task.target_schedule is None)
        self._rate = np.full(m, self.plant.ramp.rates[0])
        # Where a vehicle's stream holds more than its start draws (observation noise, domain
        # randomisation), each reset draws from it one vehicle at a time, in the single env's
        # order (`draw_episode`); otherwise the starts are drawn ahead in blocks.
        self._one_by_one = self.randomization is not None or bool(self.observation_noise)
        self._plants = [self.plant] * m  # each vehicle's plant this episode
        self._noise = np.full(n, self.observation_noise)  # each vehicle's noise std this episode
        self._delay = np.zeros(n, dtype=np.int64)  # each vehicle's observation delay, steps
        most = 0 if self.randomization is None else self.randomization.observation_delay
        # _history[j, i]: what vehicle i would have seen j steps ago (its delayed observations)
        self._history = (np.zeros((most + 1, n, len(OBSERVATION_NAMES)), dtype=np.float32)
                         if most else None)
        self._matrices = self.plant.stacked_matrices  # one plant, or stacks of one per vehicle
        self._stacks = None  # those stacks, written at each reset (read-only in _matrices)
        if self.randomization is not None and self.plant.exact:
            self._stacks = StepMatrices(*(np.repeat(x, m, axis=0) for x in self._matrices))
            self._matrices = StepMatrices(*(_read_only(x) for x in self._stacks))
        self._no_draws = np.empty((n, 0, 3))  # step_batch: the caller has drawn the starts
        self._clipped, self._peak = np.zeros(m), np.zeros(m)  # scratch of step_batch
        self._cause, self._exhausted = np.zeros(m, dtype=np.int64), np.zeros(n, dtype=np.int64)
        d, task = self.start, self.task
        self._start_consts = np.array([
            task.target_depth, d.depth, task.alpha_0, d.alpha, d.omega, task.k_0,
            float(weight(self.params, 0.0)), self.params.speed])  # for kernels.draw_starts

    # --- what each vehicle's episode drew, as the single env's attributes of the same names ---
    PER_VEHICLE = ("true_params", "true_observation_delay", "true_observation_noise")
    """Attributes that hold one value per vehicle (a sequence of ``num_envs``): a wrapper that
    presents the batch as N envs (``train.vecenv.GymnasiumVecEnvAdapter.get_attr``) gives env i
    its own."""

    @property
    def true_params(self) -> tuple[VehicleParams, ...]:
        """Each vehicle's parameters this episode (the nominal ``params`` without domain
        randomisation)."""
        return tuple(plant.params for plant in self._plants[:self.num_envs])

    @property
    def true_observation_delay(self) -> np.ndarray:
        """(N,) steps each vehicle's observation lags its state this episode."""
        return self._delay.copy()

    @property
    def true_observation_noise(self) -> np.ndarray:
        """(N,) std of each vehicle's observation noise this episode (scaled units)."""
        return self._noise.copy()

    # --- internals ------------------------------------------------------------------------------
    def _python_resets(self) -> bool:
        """Whether resets draw one vehicle at a time here (else from the drawn-ahead blocks,
        in the compiled step too)."""
        return self._one_by_one or (self._options is not None and "state" in self._options)

    def _reset_rows(self, rows: np.ndarray) -> None:
        """Draw new episodes for vehicles ``rows``, each from its own stream."""
        # A state array is never written once made (the infos returned are views of it):
        self._state = self._state.copy()
        if self._python_resets():
            for i in rows:
                self._reset_vehicle(int(i))
        else:  # (len(rows), 3) draws: depth, α, ω, as the single env draws them
            draw_starts(self._state, rows, self._start_draws(rows), self._start_consts)
            self._prev_action[rows] = 0.0  # the trim rudder
        self._integral[rows] = 0.0
        self._steps[rows] = 0

    def _reset_vehicle(self, i: int) -> None:
        """Vehicle i's new episode (`draw_episode`): its plant, noise, delay and start."""
        episode = draw_episode(self.task, self.start, self.randomization, self.plant,
                               self.observation_noise, self._rngs[i], self._options)
        s, plant = episode.start, episode.plant
        self._state[:, i] = plant.initial_state(
            -s["depth"], s["theta"], s["alpha"], s["omega"], s["rudder"])[:, 0]
        self._prev_action[i] = (s["rudder"] - self.task.k_0) / self.params.rudder_authority
        if self.randomization is not None:
            self._plants[i] = plant
            self._noise[i], self._delay[i] = episode.noise, episode.delay
            self._rate[i] = plant.ramp.rates[0]
            if plant.exact:
                for stack, x in zip(self._stacks, plant.matrices):
                    stack[i] = x

    def _start_draws(self, rows: np.ndarray) -> np.ndarray:
        """The three U(−1, 1) start draws of each vehicle in ``rows``, from its own stream.

        The streams hold nothing else here (no noise, no domain randomisation), so each is
        drawn ahead in blocks (a block of 3B uniforms is the same numbers as B draws of 3): one
        fancy index per step instead of a Python call per vehicle.
        """
        empty = rows[self._cursor[rows] >= _BLOCK]
        for i in empty:
            self._refill(i)
        u = self._buffer[rows, self._cursor[rows]]
        self._cursor[rows] += 1
        return u

    def _refill(self, i: int) -> None:
        """The next block of vehicle i's start draws."""
        self._buffer[i] = self._rngs[i].uniform(-1.0, 1.0, size=3 * _BLOCK).reshape(_BLOCK, 3)
        self._cursor[i] = 0

    def _observe(self, rows: np.ndarray | None = None) -> np.ndarray:
        """Observe vehicles ``rows`` (default all; noise drawn only for them); the others keep
        the observation they last returned."""
        n = self.num_envs
        state = self._state[:, :n] if rows is None else self._state[:, rows]
        integral = self._integral[:n] if rows is None else self._integral[rows]
        target = self._target if np.ndim(self._target) == 0 else (
            self._target[:n] if rows is None else self._target[rows])
        obs = self.task.observe(state, integral, target)
        if self._one_by_one:
            rows_ = np.arange(n) if rows is None else rows
            obs = self._noisy(obs, rows_)
            if self._history is not None:  # a fresh start sees its first state at every delay
                self._history[:, rows_] = obs
        if rows is None:
            self._obs = obs
            return obs
        self._obs = self._obs.copy()  # the one returned last is the caller's now
        self._obs[rows] = obs
        return self._obs

    def _noisy(self, obs: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """As the single env: this episode's Gaussian noise on the float32 observations
        ``obs`` (len(rows), 7) of vehicles ``rows``, clipped again; each vehicle's draws from
        its own stream, none where its noise is 0."""
        noisy = np.flatnonzero(self._noise[rows] > 0.0)
        if not noisy.size:
            return obs
        z = np.array([self._rngs[rows[j]].standard_normal(obs.shape[1]) for j in noisy])
        obs = obs.copy()
        obs[noisy] = np.minimum(np.maximum(obs[noisy] + self._noise[rows[noisy], None] * z,
                                           -OBSERVATION_BOUND), OBSERVATION_BOUND)
        return obs

    def _seen(self, obs: np.ndarray, fresh: np.ndarray) -> np.ndarray:
        """What every vehicle sees after a step of true observations ``obs`` (N, 7): its
        noise, then its delay (``fresh``: the vehicles at a fresh start, which see it at every
        delay, as a single env's reset)."""
        obs = self._noisy(obs, np.arange(self.num_envs))
        h = self._history
        if h is None:
            return obs
        h[1:] = h[:-1]
        h[0] = obs
        h[:, fresh] = obs[fresh]
        return h[self._delay, np.arange(self.num_envs)]

    def _infos_from(self, state: np.ndarray, info: np.ndarray, cause: np.ndarray,
                    mask: np.ndarray | None = None) -> dict[str, Any]:
        """Batched infos of the first N vehicles, each key followed by its ``_key`` mask
        (default all) as ``SyncVectorEnv`` lays them out: STATE_INFOS as rows of one copy of
        ``state`` (writable, the caller's own), the rest as views of the fresh
        ``info`` (task.COMPUTED_INFOS then REWARD_TERMS)."""
        n = self.num_envs
        mask = np.ones(n, dtype=bool) if mask is None else mask  # one per step, for every key
        infos: dict[str, Any] = {}
        state = state[:, :n].copy()
        for key, mask_key, of_state, row in _INFO_LAYOUT:
            infos[key] = state[row] if of_state else info[row, :n]
            infos[mask_key] = mask
        infos["termination"] = cause[:n].copy()  # int64 codes of TERMINATION_CAUSES
        infos["_termination"] = mask
        terms: dict[str, Any] = {}
        for key, mask_key, row in _TERM_LAYOUT:
            terms[key] = info[row, :n]
            terms[mask_key] = mask
        infos["reward_terms"] = terms
        infos["_reward_terms"] = mask
        return infos

    def _reset_infos(self, mask: np.ndarray | None = None) -> dict[str, Any]:
        """Infos of a reset (every vehicle at its current state: a fresh start where reset,
        nothing earned, not ended), in the layout of a step's."""
        n, s = self.num_envs, self._state
        info = np.zeros((N_INFO_ROWS, n))
        row = dict(zip(COMPUTED_INFOS, info))
        row["depth"][:] = -s[Y, :n]
        row["depth_error"][:] = row["depth"] - (
            self._target if np.ndim(self._target) == 0 else self._target[:n])
        row["alpha_peak"][:] = np.abs(s[ALPHA, :n])
        row["rudder_command"][:] = s[RUDDER, :n]
        row["time"][:] = self._steps[:n] * self.control_period
        return self._infos_from(s, info, np.zeros(n, dtype=np.int64), mask)

    def _partial_reset(self, mask: np.ndarray, seed: Any, options: dict[str, Any] | None
                       ) -> tuple[np.ndarray, dict[str, Any]]:
        if self._state is None:
            raise RuntimeError("call reset() without a reset_mask first")
        rows = np.flatnonzero(mask)
        if seed is not None:
            seeds = [int(seed) + i for i in range(self.num_envs)] if isinstance(
                seed, (int, np.integer)) else list(seed)
            for i in rows:
                self._rngs[i] = seeding.np_random(seeds[i])[0]
                self._cursor[i] = _BLOCK
        start_state(self.task, self.start, np.random.default_rng(0), options)  # validate
        self._options = options
        self._reset_rows(rows)
        self._state.flags.writeable = False
        self._target = self.task.target_at(self._steps * self.control_period)
        self._prev_done[rows] = False
        return self._observe(rows), self._reset_infos(mask)

    def _physics(self, command: np.ndarray, hold: np.ndarray | None
                 ) -> tuple[np.ndarray, np.ndarray]:
        """The general path's physics: ``Plant.step`` of the batch, or of each vehicle on its
        own plant under domain randomisation."""
        time = self._steps * self.control_period
        if self.randomization is None:
            return self.plant.step(self._state, command, time, hold=hold)
        new, peak = np.empty_like(self._state), np.empty(self._m)
        for i, plant in enumerate(self._plants):
            new[:, i:i + 1], peak[i:i + 1] = plant.step(
                self._state[:, i:i + 1], command[i:i + 1], time[i:i + 1],
                hold=None if hold is None else hold[i:i + 1])
        return new, peak

    # --- gymnasium API --------------------------------------------------------------------------
    def reset(self, *, seed: int | list[int] | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset every vehicle. ``seed``: an int s (vehicle i gets s + i), a list of N seeds,
        or None (continue each vehicle's stream; fresh entropy on the first reset).

        ``options["reset_mask"]`` (bool array of shape (N,)) resets only those vehicles, as
        Gymnasium's ``SyncVectorEnv`` does; the others keep their state and their pending
        autoreset is cleared only where the mask is true.
        """
        n = self.num_envs
        if options is not None and "reset_mask" in options:
            options = dict(options)
            mask = options.pop("reset_mask")
            if not (isinstance(mask, np.ndarray) and mask.dtype == np.bool_
                    and mask.shape == (n,)):
                raise ValueError(f"options['reset_mask'] must be a bool array of shape ({n},), "
                                 f"got {mask!r}")
            return self._partial_reset(mask, seed, options or None)
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            seeds: list[int | None] = [int(seed) + i for i in range(n)]
        elif seed is None:
            seeds = [None] * n
        elif isinstance(seed, (list, tuple)) and len(seed) == n:
            seeds = list(seed)
        else:
            raise ValueError(f"seed must be an int, None or a list of {n} seeds, got {seed!r}")
        if seed is not None or not self._rngs:
            self._rngs = [seeding.np_random(s)[0] for s in seeds]
            self._cursor[:] = _BLOCK
        if seed is not None:
            super().reset(seed=seeds[0])
        start_state(self.task, self.start, np.random.default_rng(0), options)  # validate first
        self._options = options
        self._state = np.empty((N_STATE, self._m))
        self._reset_rows(np.arange(n))
        self._state[:, n:] = self._state[:, :1]  # the idle padding vehicles (see __init__)
        self._state.flags.writeable = False
        self._target = self.task.target_at(self._steps * self.control_period)
        self._prev_done[:] = False
        self._prev_done[n:] = True
        return self._observe(), self._reset_infos()

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                 np.ndarray, dict[str, Any]]:
        if self._state is None:
            raise RuntimeError("call reset() before step()")
        n = self.num_envs
        a = np.asarray(actions)
        if a.dtype != np.float32:
            a = np.asarray(a, dtype=np.float64)
        if a.shape not in ((n, 1), (n,)):
            raise ValueError(f"actions must have shape ({n}, 1), got shape {a.shape}")
        a = a.reshape(n)
        python_resets = self._python_resets()
        if not self._fast or python_resets:  # checked before any reset draws
            if not np.isfinite(a).all():
                raise ValueError(
                    f"actions must be finite, got {a[~np.isfinite(a)][:3]} among them")
        # Next-step autoreset: the vehicles whose episode ended last step start a new one now
        # and ignore the action. Drawn here, or in the compiled step from the drawn-ahead
        # starts; the physics holds them (`hold`).
        fresh = self._prev_done[:n].copy()
        if (python_resets or not self._fast) and fresh.any():
            self._reset_rows(np.flatnonzero(fresh))
        if self._fast:
            return self._step_fast(a, self._no_draws if python_resets else self._buffer, fresh)
        a = np.clip(a, -1.0, 1.0).astype(np.float64)
        task, m = self.task, self._m
        if m > n:  # the padding vehicles hold their trim rudder
            a = np.concatenate((a, np.zeros(m - n)))
        command = task.command(a)
        hold = self._prev_done if (fresh.any() or m > n) else None
        self._state, peak = self._physics(command, hold)
        self._state.flags.writeable = False
        dt = self.control_period
        if task.target_schedule is None:
            target = self._target_full
        else:
            new_steps = self._steps + 1 if hold is None else np.where(hold, 0, self._steps + 1)
            target = np.ascontiguousarray(np.broadcast_to(task.target_at(new_steps * dt), (m,)),
                                          dtype=float)
        self._target = target
        obs, reward, terminated, truncated, cause, info = task.step(
            self._state, peak, a, command, self._prev_action, self._integral, self._steps,
            target, hold)
        self._prev_done = terminated | truncated
        self._prev_done[n:] = True
        obs = obs[:n]
        if self._one_by_one:
            obs = self._seen(obs, fresh)
        self._obs = obs
        return obs, reward[:n], terminated[:n], truncated[:n], self._infos_from(self._state, info,
                                                                               cause)

    def _step_fast(self, a: np.ndarray, draws: np.ndarray, fresh: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """``step`` in the default configuration, one compiled call (``step_batch``); ``draws``:
        the drawn-ahead starts, or none where `step` has reset the ``fresh`` vehicles."""
        n, m = self.num_envs, self._m
        new, cause = np.empty((N_STATE, m)), self._cause
        obs = np.empty((len(OBSERVATION_NAMES), n), dtype=np.float32)
        info, reward = np.empty((N_INFO_ROWS, m)), np.empty(m)
        terminated, truncated = np.empty(m, dtype=np.bool_), np.empty(m, dtype=np.bool_)
        # The kernel only reads the state; it is writeable for the call (the arrays handed out
        # before keep their own flags) so that step_physics sees one state type in both of the
        # kernel's branches, and in the single env's, and compiles once.
        state = self._state
        state.flags.writeable = True
        try:
            exhausted = step_batch(state, a, self._prev_done, draws, self._cursor,
                                   self._start_consts, *self._matrices, self.params.alpha_limit,
                                   self._rate, self._target_full,
                                   self.task.consts, self._integral, self._prev_action,
                                   self._steps, new, self._peak, obs, info, terminated,
                                   truncated, cause, reward, self._clipped, self._exhausted)
        finally:
            state.flags.writeable = False
        if exhausted == -1:
            raise ValueError(f"actions must be finite, got {a[~np.isfinite(a)][:3]} among them")
        self._state = new
        new.flags.writeable = False
        if exhausted == -2:
            raise FloatingPointError(f"the physics produced a non-finite state {new.T}")
        for i in self._exhausted[:exhausted]:
            self._refill(i)
        self._target = self._target_full
        obs = obs.T
        if self._one_by_one:
            obs = self._seen(obs, fresh)
        self._obs = obs
        return obs, reward[:n], terminated[:n], truncated[:n], self._infos_from(
            new, info, cause)
