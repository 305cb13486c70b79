"""Paired validation of trained agents against the tuned PID and the paper's law, on episode seeds
that neither training, tuning nor the benchmark use (default 5000..5199).

    python benchmarks/validate_agent.py ppo=runs/ppo_s0 [sac=runs/sac_s0 ...] [--scenario nominal]

For each agent and scenario: mean RMS depth error, α-limit endings, and the paired per-episode
difference agent − controller (mean ± 1.96 σ/√n) against each reference controller.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from train.benchmark import paired_difference, scenario_kwargs  # noqa: E402
from train.evaluation import ENV_ID, evaluate  # noqa: E402
from train.policies import load_policy  # noqa: E402

REFERENCES = ("pid", "sign_switching_pid")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("agents", nargs="+", metavar="SPEC")
    p.add_argument("--scenario", action="append", default=None)
    p.add_argument("--episodes", type=int, default=200)
    p.add_argument("--seed", type=int, default=5000)
    p.add_argument("--cache", default="runs/validation_cache",
                   help="folder of the reference controllers' per-episode metrics")
    p.add_argument("--json", default=None, help="append one JSON line per agent and scenario")
    args = p.parse_args()
    scenarios = args.scenario or ["nominal", "randomised"]
    for scenario in scenarios:
        kwargs = scenario_kwargs(scenario)
        refs = {}
        for ref in REFERENCES:
            cache = Path(args.cache) / f"{ref}_{scenario}_{args.seed}_{args.episodes}.npz"
            if cache.is_file():
                refs[ref] = dict(np.load(cache))
                continue
            refs[ref] = evaluate(load_policy(ref, env=gym.make(ENV_ID, **kwargs)), args.episodes,
                                 args.seed, kwargs).metrics
            cache.parent.mkdir(parents=True, exist_ok=True)
            np.savez(cache, **refs[ref])
        for spec in args.agents:
            m = evaluate(load_policy(spec, env=gym.make(ENV_ID, **kwargs)), args.episodes,
                         args.seed, kwargs).metrics
            rms = m["rms_depth_error"]
            out = {"agent": spec, "scenario": scenario, "rms": float(rms.mean()),
                   "alpha_endings": int(m["alpha_limit_rate"].sum()),
                   "other_endings": int(m["broach_rate"].sum() + m["depth_limit_rate"].sum())}
            line = (f"{scenario:10s} {spec:40s} rms {rms.mean():.4f}"
                    f"  α-end {out['alpha_endings']:3d}  other-end {out['other_endings']}")
            for ref, rm in refs.items():
                d, h = paired_difference(rms, rm["rms_depth_error"])
                out[f"d_{ref}"], out[f"ci_{ref}"] = d, h
                out[f"rms_{ref}"] = float(rm["rms_depth_error"].mean())
                ok = "WIN" if d + h < 0 else "---"
                line += f" | −{ref} {d:+.4f}±{h:.4f} {ok} ({rm['rms_depth_error'].mean():.4f})"
            print(line, flush=True)
            if args.json:
                with open(args.json, "a", encoding="utf-8") as f:
                    f.write(json.dumps(out) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
