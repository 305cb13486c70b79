"""The paper's Section 4 run with the sign-switching law: analogues of Figs. 10-11.

    python -m baselines.paper_scenario [--out docs/figures] [--delta-k-deg 1.0]

Two runs of ``SupercavDepth-v0`` with ``scenario="paper"`` (2 m, 4 s, 240 ms pitch-control
sampling, 20 ms head-rudder conversion, the booster's weight ramp for 0.5 s then the
sustainer's), from exact trim, driven by ``SignSwitchingPID`` with Δk = 1° (docs/model.md §5):

- constant speed (paper assumption 5), and
- ``speed_model="varying"``: v̇ = (T(t) − D(v))/m − g sin Θ with the booster's 25 kN for 0.5 s,
  then a sustainer whose thrust equals the cruise drag.

What a pitch-plane model cannot represent and is not faked: the launch at 44 m/s (below
supercavitation speed, docs/model.md §4: the runs start at the 200 m/s cruise, so the booster
accelerates a vehicle that is already cruising), the thrust misalignment of 0.4° in the
horizontal plane and the initial roll of 20° (out of plane, docs/model.md §3.10).

Writes ``fig10_speed_range.png`` (speed and range) and ``fig11_alpha_theta.png`` (α against
±α_S, and θ) to ``--out``, and prints the peak |α|/α_S and the final depth of each run.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import gymnasium as gym
import numpy as np

import supercav_env  # noqa: F401  (registers the id)
from supercav_env.params import DEG, VehicleParams

from .controllers import SignSwitchingPID
from .rollout import ended_by


def run(params: VehicleParams, delta_k: float) -> dict[str, np.ndarray]:
    """One episode from exact trim; per-step arrays of time, speed, range, depth, α, θ, rudder."""
    env = gym.make("SupercavDepth-v0", params=params, scenario="paper",
                   terminate_on_alpha_limit=False)
    ctrl = SignSwitchingPID.from_env(env, delta_k=delta_k)
    obs, info = env.reset(seed=0, options={"state": {}})
    rows, state, start = [info], None, True
    done = False
    while not done:
        action, state = ctrl.predict(obs, state=state, episode_start=start)
        start = False
        obs, _, terminated, truncated, info = env.step(action)
        rows.append(info)
        done = terminated or truncated
    out = {k: np.array([r[k] for r in rows]) for k in
           ("time", "speed", "depth", "alpha", "alpha_peak", "theta", "rudder")}
    dt = np.diff(out["time"], prepend=0.0)
    out["range"] = np.cumsum(out["speed"] * dt)  # x ≈ ∫ v dt (small flight-path angles)
    out["termination"] = ended_by(info["termination"])
    return out


def figures(runs: dict[str, dict[str, np.ndarray]], alpha_limit: float, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_v, ax_x) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    for label, r in runs.items():
        ax_v.plot(r["time"], r["speed"], drawstyle="steps-post", label=label)
        ax_x.plot(r["time"], r["range"], label=label)
    ax_v.set_ylabel("speed v (m/s)")
    ax_x.set_ylabel("range x (m)")
    ax_x.set_xlabel("time t (s)")
    ax_v.set_title("Fig. 10 analogue: speed and range (paper scenario, sign-switching law)")
    for ax in (ax_v, ax_x):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig10_speed_range.png", dpi=110)
    plt.close(fig)

    fig, (ax_a, ax_t) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    for label, r in runs.items():
        ax_a.plot(r["time"], np.degrees(r["alpha"]), marker=".", label=f"α, {label}")
        ax_t.plot(r["time"], np.degrees(r["theta"]), marker=".", label=f"θ, {label}")
    for sign in (1, -1):
        ax_a.axhline(sign * math.degrees(alpha_limit), color="tab:red", ls="--", lw=1)
    ax_a.text(0.02, math.degrees(alpha_limit) * 0.9, "±α_S", color="tab:red", fontsize=8,
              va="top")
    ax_a.set_ylabel("angle of attack α (deg)")
    ax_t.set_ylabel("pitch attitude θ (deg)")
    ax_t.set_xlabel("time t (s), samples every 240 ms")
    ax_a.set_title("Fig. 11 analogue: attack angle and pitch attitude")
    for ax in (ax_a, ax_t):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig11_alpha_theta.png", dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m baselines.paper_scenario",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("docs/figures"))
    parser.add_argument("--delta-k-deg", type=float, default=1.0,
                        help="relay amplitude Δk in degrees (default 1.0, docs/model.md §5)")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    nominal = VehicleParams()
    varying = VehicleParams(speed_model="varying",
                            thrust=((0.5, 25e3), (math.inf, nominal.cruise_drag)))
    delta_k = args.delta_k_deg * DEG
    runs = {"constant speed": run(nominal, delta_k), "varying speed": run(varying, delta_k)}
    figures(runs, nominal.alpha_limit, args.out)
    for label, r in runs.items():
        print(f"{label:15s}: peak |alpha|/alpha_S = {r['alpha_peak'].max() / nominal.alpha_limit:.3f}, "
              f"final depth {r['depth'][-1]:.3f} m, speed {r['speed'].min():.1f}-"
              f"{r['speed'].max():.1f} m/s, ended by {r['termination'] or 'truncation'}")
    print(f"wrote {args.out / 'fig10_speed_range.png'} and {args.out / 'fig11_alpha_theta.png'}")


if __name__ == "__main__":
    main()
