"""Command line: ``python -m train ppo|sac|evaluate|benchmark|render|sweep ...`` (``--help`` on each)."""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence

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
        p.add_argument("--candidates", type=int, default=None,
                       help="runs trained side by side, the best on the selection episodes "
                            "kept (default: candidates of the YAML; 1 for a single run)")
        p.add_argument("--env-kwargs", nargs="*", default=[], metavar="K=V",
                       help="env kwargs, e.g. control_period=0.24 reward_weights.alpha_margin=0.7")
        p.add_argument("--out", default=None, help=f"run folder (default runs/{algo})")
        p.add_argument("--resume", default=None, metavar="PATH",
                       help="continue from a run folder, model.zip or checkpoint .zip")
        p.add_argument("--vec", choices=("dummy", "native"), default="native",
                       help="vector env for n_envs > 1: the env's native numpy vector env via "
                            "train.vecenv.GymnasiumVecEnvAdapter (default) or SB3's DummyVecEnv")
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

    from .render import add_arguments as render_arguments
    p = sub.add_parser("render", help="a PNG strip of frames from one episode of a controller")
    render_arguments(p)

    p = sub.add_parser(
        "sweep", help="(algorithm, seed, scenario) trials on Ray Tune, then the aggregate table",
        description="Train every (algorithm, seed, scenario) as a Ray Tune trial (the same "
                    "training as `python -m train ppo|sac`), then evaluate each final model on "
                    "its scenario and write the mean and 95 % t-interval over seeds. Rerunning "
                    "the same command on the same --out resumes an interrupted sweep. Needs "
                    "pip install 'supercav-env[ray]'.")
    p.add_argument("--algo", required=True, metavar="LIST",
                   help=f"comma-separated algorithms out of {','.join(ALGOS)}, e.g. ppo,sac")
    p.add_argument("--seeds", required=True, metavar="SEEDS",
                   help="training seeds: a list and/or ranges, e.g. 0-9, 0,2,5 or 0-3,7")
    p.add_argument("--scenarios", required=True, metavar="LIST",
                   help=f"comma-separated scenarios out of {','.join(SCENARIOS)}")
    p.add_argument("--timesteps", type=int, default=None,
                   help="total env steps per trial (default: each algorithm's YAML n_timesteps)")
    p.add_argument("--address", default=None,
                   help="an existing Ray cluster: auto, HOST:PORT or ray://HOST:10001 "
                        "(default: start a local Ray instance)")
    p.add_argument("--out", default="runs/sweep",
                   help="sweep folder, on storage every node sees (default runs/sweep)")
    p.add_argument("--name", default="sweep",
                   help="experiment name: its folder in --out and the aggregate's file names "
                        "(default sweep)")
    p.add_argument("--episodes", type=int, default=100,
                   help="evaluation episodes per trial for the aggregate (default 100)")
    p.add_argument("--eval-seed", type=int, default=0,
                   help="seed of the first evaluation episode (default 0, the benchmark's)")
    p.add_argument("--n-envs", type=int, default=None,
                   help="training envs per trial (default: n_envs of the YAML)")
    p.add_argument("--vec", choices=("dummy", "native"), default="native",
                   help="vector env for n_envs > 1 (as for python -m train ppo)")
    p.add_argument("--eval-every", type=int, default=None,
                   help="timesteps between EvalCallback evaluations (default 500000)")
    p.add_argument("--checkpoint-every", type=int, default=None,
                   help="timesteps between checkpoints, the points a trial resumes from "
                        "(default 100000)")
    p.add_argument("--cpus-per-trial", type=float, default=1.0,
                   help="CPUs each trial requests; trials in parallel = CPUs / this (default 1)")
    p.add_argument("--num-cpus", type=int, default=None,
                   help="CPUs of the local Ray instance (default: all; not with --address)")
    p.add_argument("--max-concurrent", type=int, default=None,
                   help="at most this many trials at once (default: as many as the CPUs fit)")
    p.add_argument("--max-failures", type=int, default=2,
                   help="retries of a failed trial from its latest checkpoint (default 2)")
    p.add_argument("--quiet", action="store_true", help="no Tune progress tables")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    if args.command in ALGOS:
        from .training import CHECKPOINT_EVERY, EVAL_EVERY, train
        start = time.perf_counter()
        run = train(args.command, timesteps=args.timesteps, seed=args.seed, n_envs=args.n_envs,
                    env_kwargs=parse_env_kwargs(args.env_kwargs), out=args.out,
                    resume=args.resume, vec=args.vec, hyperparams_file=args.conf_file,
                    progress_bar=not args.no_progress_bar,
                    eval_every=args.eval_every or EVAL_EVERY,
                    checkpoint_every=args.checkpoint_every or CHECKPOINT_EVERY,
                    candidates=args.candidates)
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
    if args.command == "render":
        from .render import run
        return run(args)
    if args.command == "sweep":
        return _sweep(parser, args)
    raise AssertionError(args.command)


def _sweep(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    """``python -m train sweep``: bad arguments are usage errors (exit 2), a missing Ray too."""
    from . import sweep
    try:
        spec = sweep.SweepSpec(
            algos=tuple(sweep.parse_algos(args.algo)), seeds=tuple(sweep.parse_seeds(args.seeds)),
            scenarios=tuple(sweep.parse_scenarios(args.scenarios)), timesteps=args.timesteps,
            n_envs=args.n_envs, vec=args.vec, eval_every=args.eval_every,
            checkpoint_every=args.checkpoint_every)
        return sweep.sweep(spec, out=args.out, name=args.name, episodes=args.episodes,
                           eval_seed=args.eval_seed, address=args.address, num_cpus=args.num_cpus,
                           cpus_per_trial=args.cpus_per_trial, max_failures=args.max_failures,
                           max_concurrent=args.max_concurrent, verbose=0 if args.quiet else 1)
    except sweep.RayNotInstalled as exc:
        parser.exit(2, f"{parser.prog} sweep: error: {exc}\n")
    except ValueError as exc:
        parser.exit(2, f"{parser.prog} sweep: error: {exc}\n")
    return 0  # unreachable: parser.exit raises SystemExit


if __name__ == "__main__":
    sys.exit(main())
