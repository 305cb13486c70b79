"""Command line: ``python -m train ppo|sac|evaluate|benchmark ...`` (``--help`` on each)."""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Sequence

from .config import ALGOS, parse_env_kwargs


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m train",
        description="Train, evaluate and benchmark depth controllers on SupercavDepth-v0.")
    sub = parser.add_subparsers(dest="command", required=True)

    for algo in ALGOS:
        p = sub.add_parser(algo, help=f"train {algo.upper()} (stable-baselines3)")
        p.add_argument("--timesteps", type=int, default=None,
                       help="total env steps (default: n_timesteps of the YAML)")
        p.add_argument("--seed", type=int, default=0, help="run seed (default 0)")
        p.add_argument("--n-envs", type=int, default=None,
                       help="training envs (default: n_envs of the YAML)")
        p.add_argument("--env-kwargs", nargs="*", default=[], metavar="K=V",
                       help="env kwargs, e.g. control_period=0.24 reward_weights.alpha_margin=0.7")
        p.add_argument("--out", default=None, help=f"run folder (default runs/{algo})")
        p.add_argument("--resume", default=None, metavar="PATH",
                       help="continue from a run folder, model.zip or checkpoint .zip")
        p.add_argument("--vec", choices=("dummy", "native"), default="dummy",
                       help="vector env for n_envs > 1: SB3 DummyVecEnv (default) or the env's "
                            "native numpy vector env via train.vecenv.GymnasiumVecEnvAdapter")
        p.add_argument("--conf-file", default=None,
                       help=f"rl-zoo3 hyperparameter YAML (default train/hyperparams/{algo}.yml)")
        p.add_argument("--no-progress-bar", action="store_true", help="no progress bar")
        p.add_argument("--eval-every", type=int, default=None,
                       help="timesteps between EvalCallback evaluations")
        p.add_argument("--checkpoint-every", type=int, default=None,
                       help="timesteps between checkpoints")

    from .benchmark import SCENARIOS
    p = sub.add_parser("evaluate", help="metrics of one or more policies on one scenario")
    p.add_argument("--policy", action="append", required=True, metavar="SPEC",
                   help="sign_switching_pid, pid, pi, trim_hold, lqi, mpc, ppo, sac, ppo=PATH, "
                        "sac=PATH "
                        "(repeatable)")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--seed", type=int, default=0, help="seed of the first episode (default 0)")
    p.add_argument("--scenario", default="nominal", choices=list(SCENARIOS))
    p.add_argument("--env-kwargs", nargs="*", default=[], metavar="K=V",
                   help="extra env kwargs over the scenario's")
    p.add_argument("--json", action="store_true", help="print the summaries as JSON")

    p = sub.add_parser("benchmark", help="every controller on the standard scenarios")
    p.add_argument("--out", default="runs/benchmark", help="output folder (default runs/benchmark)")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--policy", action="append", default=None, metavar="SPEC",
                   help="controllers (default: all classical and the shipped agents)")
    p.add_argument("--scenario", action="append", default=None, choices=list(SCENARIOS))
    p.add_argument("--no-figures", action="store_true")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.command in ALGOS:
        from .training import CHECKPOINT_EVERY, EVAL_EVERY, train
        start = time.perf_counter()
        run = train(args.command, timesteps=args.timesteps, seed=args.seed, n_envs=args.n_envs,
                    env_kwargs=parse_env_kwargs(args.env_kwargs), out=args.out,
                    resume=args.resume, vec=args.vec, hyperparams_file=args.conf_file,
                    progress_bar=not args.no_progress_bar,
                    eval_every=args.eval_every or EVAL_EVERY,
                    checkpoint_every=args.checkpoint_every or CHECKPOINT_EVERY)
        print(f"run folder: {run} ({time.perf_counter() - start:.1f} s)")
        return 0
    if args.command == "evaluate":
        import gymnasium as gym

        from .benchmark import markdown_table, scenario_kwargs
        from .config import build_env_kwargs
        from .evaluation import ENV_ID, evaluate
        from .policies import load_policy
        kwargs = {**scenario_kwargs(args.scenario),
                  **build_env_kwargs(parse_env_kwargs(args.env_kwargs))}
        results = {}
        for spec in args.policy:
            policy = load_policy(spec, env=gym.make(ENV_ID, **kwargs))
            results[spec] = evaluate(policy, args.episodes, args.seed, kwargs)
        if args.json:
            print(json.dumps({spec: ev.summary for spec, ev in results.items()}, indent=1))
        else:
            print(markdown_table({args.scenario: results}))
        return 0
    if args.command == "benchmark":
        from .benchmark import BENCHMARK_POLICIES, benchmark
        start = time.perf_counter()
        benchmark(args.out, args.episodes, args.seed, args.policy or BENCHMARK_POLICIES,
                  args.scenario, figures=not args.no_figures)
        print(f"benchmark runtime {time.perf_counter() - start:.1f} s")
        return 0
    raise AssertionError(args.command)


if __name__ == "__main__":
    sys.exit(main())
