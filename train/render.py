"""``python -m train render``: a PNG strip of frames from one seeded episode of any controller.

    python -m train render --out docs/figures/render_strip.png --policy ppo

The frames are `supercav_env.render`'s; the controller comes from `train.load_policy`, so every
name of the registry (and ``ppo=PATH``) works.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import gymnasium as gym

from supercav_env import ENV_ID
from supercav_env.render import episode_frames, strip

from .policies import POLICY_SPECS, load_policy

STRIP_SEED = 3
"""Reset seed of the README strip: the default task's start 0.25 m shallower than the target."""
STRIP_TIMES = (0.0, 0.2, 0.4, 0.8, 4.0)
"""s: times of the README strip's frames (the transient, then the end of the episode)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``render`` subcommand's arguments."""
    parser.add_argument("--out", required=True, help="output PNG path")
    parser.add_argument("--policy", default="pid",
                        help=f"one of {', '.join(POLICY_SPECS)} or ppo=PATH (default pid)")
    parser.add_argument("--times", type=float, nargs="+", default=None,
                        help=f"times of the frames, s (default {' '.join(map(str, STRIP_TIMES))})")
    parser.add_argument("--frames", type=int, default=None,
                        help="instead of --times: this many frames evenly spaced over the episode")
    parser.add_argument("--seed", type=int, default=STRIP_SEED,
                        help=f"reset seed (default {STRIP_SEED}: a start 0.25 m shallow)")
    parser.add_argument("--env-id", default=ENV_ID, help=f"registered env id (default {ENV_ID})")


def render_strip(out: str | Path, policy: str = "pid", seed: int = STRIP_SEED,
                 times: Sequence[float] | None = STRIP_TIMES, frames: int = 5,
                 env_id: str = ENV_ID) -> list[float]:
    """Write the strip of ``policy`` (a `load_policy` spec) on ``env_id`` to ``out``; returns
    the frames' times, s."""
    from PIL import Image  # Pillow: a dependency of matplotlib

    kwargs = dict(gym.spec(env_id).kwargs)
    controller = load_policy(policy, env=gym.make(env_id))
    shots, stamps = episode_frames(controller, seed, frames, env_kwargs=kwargs, times=times)
    out = Path(out).resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(strip(shots)).save(out, optimize=True)
    return stamps


def run(args: argparse.Namespace) -> int:
    times = args.times if args.times is not None or args.frames else STRIP_TIMES
    stamps = render_strip(args.out, args.policy, args.seed, times, args.frames or 5, args.env_id)
    print(f"wrote {Path(args.out).resolve()}: {len(stamps)} frames at t = "
          f"{', '.join(f'{t:.2f}' for t in stamps)} s (policy {args.policy}, seed {args.seed})")
    return 0
