"""Classical controllers for SupercavDepth-v0: the paper's sign-switching PID law (29)-(30) and
its companions (28), PI and trim hold, all with the stable-baselines3 ``predict`` contract::

    import gymnasium as gym
    import supercav_env
    from baselines import SignSwitchingPID

    env = gym.make("SupercavDepth-v0")
    ctrl = SignSwitchingPID.from_env(env)          # nominal model, tuned default gains
    obs, info = env.reset(seed=0)
    action, state = ctrl.predict(obs, state=None, episode_start=True)
    obs, reward, terminated, truncated, info = env.step(action)
    action, state = ctrl.predict(obs, state=state)   # pass the integrator back

Optimal control beside them: `LQI` (discrete LQR with integral action) and `LinearMPC`
(constrained MPC, |α| ≤ 0.89 α_S, OSQP), with the same contract and ``from_env``.

Robust baselines beside them (designed for the randomised vehicles, `baselines.robust`):
`RobustPID`, `RobustLQI`, `RobustMPC` and the H∞ `HinfController`, gains in
``baselines/robust_gains.json``.

`OpeningLimit` wraps any of them, or a trained agent: its first commands of every episode
clipped to a bound (`baselines.opening`).

Default gains: ``baselines/gains.json``, written by ``python -m baselines.tune``; the LQI and MPC
weights: ``baselines/optimal_weights.json``, written by ``python -m baselines.tune_optimal``. Golden
trajectories for the regression test: ``python -m baselines.golden``.
"""

from .controllers import (
    PI,
    PID,
    Controller,
    NominalModel,
    RelayAmplitudeWarning,
    SignSwitchingPID,
    TrimHold,
)
from .hinf import HinfController
from .lqi import LQI
from .mpc import LinearMPC
from .opening import OpeningLimit
from .robust import DesignPeriodError, RobustLQI, RobustPID
from .robust_mpc import RobustMPC

CONTROLLERS: dict[str, type] = {
    "sign_switching_pid": SignSwitchingPID,
    "pid": PID,
    "pi": PI,
    "trim_hold": TrimHold,
    "lqi": LQI,
    "mpc": LinearMPC,
    "pid_robust": RobustPID,
    "lqi_robust": RobustLQI,
    "mpc_robust": RobustMPC,
    "hinf": HinfController,
}
"""The registry of classical and optimal controllers: name → class (each has ``from_env``).
``train.load_policy`` and every command line take these names; the learned agents ("ppo",
"sac") are added there."""

__all__ = [
    "CONTROLLERS", "DesignPeriodError", "HinfController", "LQI", "LinearMPC", "PI", "PID",
    "Controller", "NominalModel", "OpeningLimit", "RelayAmplitudeWarning", "RobustLQI",
    "RobustMPC", "RobustPID", "SignSwitchingPID", "TrimHold",
]
