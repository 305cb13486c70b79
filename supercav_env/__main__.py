"""``python -m supercav_env``: a short seeded rollout of SupercavDepth-v0 with the rudder held at
trim (action 0), printing depth error and angle of attack; a smoke test of an installation."""

from __future__ import annotations

import argparse
import math

import gymnasium as gym

import supercav_env  # noqa: F401  (registers the id)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m supercav_env", description=__doc__)
    parser.add_argument("--seed", type=int, default=0, help="reset seed (default 0)")
    parser.add_argument("--every", type=int, default=20, help="print every N steps (default 20)")
    args = parser.parse_args(argv)
    env = gym.make(supercav_env.ENV_ID)
    _, info = env.reset(seed=args.seed)
    alpha_limit = env.unwrapped.params.alpha_limit
    print(f"{supercav_env.ENV_ID}, seed {args.seed}, rudder held at trim (action 0)")
    print(f"{'t [s]':>6} {'depth [m]':>10} {'error [m]':>10} {'alpha [deg]':>12} {'|alpha|/alpha_S':>16}")
    step, done = 0, False
    while True:
        if step % args.every == 0 or done:
            print(f"{info['time']:6.2f} {info['depth']:10.4f} {info['depth_error']:+10.4f} "
                  f"{math.degrees(info['alpha']):12.4f} {abs(info['alpha']) / alpha_limit:16.3f}")
        if done:
            break
        _, _, terminated, truncated, info = env.step([0.0])
        step += 1
        done = terminated or truncated
    cause = supercav_env.termination_name(info["termination"]) if info["termination"] else None
    print(f"ended by {cause or 'truncation'} at t = {info['time']:.2f} s")


if __name__ == "__main__":
    main()
