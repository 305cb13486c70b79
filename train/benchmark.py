"""The standard benchmark: every controller on a suite of named scenarios (``python -m train
benchmark``), as a Markdown table, CSV, JSON and figures.

Each scenario is a registered env id (`supercav_env.SCENARIO_IDS`), so ``gym.make(id)`` gives
the very env a row was measured on:

==============  =================================  ============================================
scenario        id                                 what it is
==============  =================================  ============================================
nominal         ``SupercavDepth-v0``               the default task: 20 ms control period,
                                                   sustainer weight ramp, start ±0.3 m
randomised      ``SupercavDepthRandomized-v0``     ``domain_randomization=True`` (randomised
                                                   vehicle, start, noise and delay)
booster         ``SupercavDepthBooster-v0``        the paper's booster weight ramp (113.6 N/s
                                                   for 0.5 s, eq. 23, then the sustainer's) at
                                                   the default 20 ms control period
paper_sampling  ``SupercavDepthPaperSampling-v0``  the paper's 240 ms sampling period
                                                   (``control_period=0.24``), default vehicle
==============  =================================  ============================================

Episodes: seeds ``seed .. seed + episodes − 1`` (default 0..99) in every scenario, the same for
every controller, disjoint from the training envs' seeds (1 000 000 and up, `train.training`), the
EvalCallback's (900 000 + run seed) and the classical tuner's (1000..1063, 2000..2099). Every
controller is built on the scenario's env (a classical controller takes that env's nominal model).
Actions are deterministic.
"""

from __future__ import annotations

import csv
import json
import math
import time
from pathlib import Path
from typing import Any, Sequence

import gymnasium as gym
import numpy as np

from supercav_env import ENV_ID, ENV_KWARGS, SCENARIO_IDS

from .evaluation import METRIC_NAMES, Evaluation, evaluate
from .policies import POLICY_SPECS, load_policy

BENCHMARK_POLICIES = POLICY_SPECS
"""Controllers of the standard benchmark, in table order (``--policy`` replaces this list)."""
BENCHMARK_EPISODES = 100
BENCHMARK_SEED = 0


def standard_scenarios() -> dict[str, dict[str, Any]]:
    """Scenario name → the keyword arguments its registered id gives ``gym.make``."""
    return {name: dict(ENV_KWARGS[env_id]) for name, env_id in SCENARIO_IDS.items()}


SCENARIOS = standard_scenarios()


def scenario_kwargs(name: str) -> dict[str, Any]:
    """The env kwargs of a named scenario."""
    if name not in SCENARIOS:
        raise ValueError(f"scenario must be one of {list(SCENARIOS)}, got {name!r}")
    return dict(SCENARIOS[name])


def run_benchmark(
    policies: Sequence[str] = BENCHMARK_POLICIES,
    scenarios: Sequence[str] | None = None,
    episodes: int = BENCHMARK_EPISODES,
    seed: int = BENCHMARK_SEED,
    skip_missing: bool = True,
) -> dict[str, dict[str, Evaluation]]:
    """``{scenario: {policy spec: Evaluation}}`` for every policy and scenario.

    A shipped agent whose files are missing is left out (with a note on stdout) if
    ``skip_missing``, else it raises.
    """
    scenarios = list(SCENARIOS) if scenarios is None else list(scenarios)
    results: dict[str, dict[str, Evaluation]] = {}
    for scenario in scenarios:
        kwargs = scenario_kwargs(scenario)
        results[scenario] = {}
        for spec in policies:
            try:
                policy = load_policy(spec, env=gym.make(ENV_ID, **kwargs))
            except FileNotFoundError as exc:
                if not skip_missing:
                    raise
                print(f"benchmark: skipping {spec!r}: {exc}")
                continue
            results[scenario][spec] = evaluate(policy, episodes, seed, kwargs)
    return results


# --- tables --------------------------------------------------------------------------------------
TABLE_COLUMNS = (
    ("rms_depth_error", "RMS depth error (m)", "{:.4f}"),
    ("final_abs_depth_error", "final abs depth error (m)", "{:.4f}"),
    ("worst_alpha_ratio", "worst α/α_S", "{:.3f}"),
    ("alpha_limit_rate", "α-limit rate", "{:.2f}"),
    ("broach_rate", "broach rate", "{:.2f}"),
    ("rudder_tv_per_s", "rudder TV (rad/s)", "{:.4f}"),
    ("switches_per_s", "switches/s", "{:.2f}"),
    ("mean_return", "return", "{:.2f}"),
)


def rows(results: dict[str, dict[str, Evaluation]]) -> list[dict[str, Any]]:
    """Flat rows (scenario, controller, every summary number) for CSV/JSON."""
    out = []
    for scenario, by_policy in results.items():
        for spec, ev in by_policy.items():
            out.append({"scenario": scenario, "controller": spec, **ev.summary})
    return out


def markdown_table(results: dict[str, dict[str, Evaluation]]) -> str:
    """Markdown: mean ± 95 % CI half-width per metric; worst α/α_S also gives the max."""
    head = ["scenario", "controller"] + [title for _, title, _ in TABLE_COLUMNS] + ["episodes"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows(results):
        cells = [row["scenario"], row["controller"]]
        for name, _, fmt in TABLE_COLUMNS:
            cell = f"{fmt.format(row[name + '_mean'])} ± {fmt.format(row[name + '_ci95'])}"
            if name == "worst_alpha_ratio":
                cell += f" (max {fmt.format(row[name + '_max'])})"
            cells.append(cell)
        cells.append(str(row["episodes"]))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def write_outputs(results: dict[str, dict[str, Evaluation]], out: str | Path,
                  figures: bool = True, header: str = "") -> dict[str, Path]:
    """Write ``benchmark.md``, ``benchmark.csv``, ``benchmark.json`` and (``figures``)
    ``trajectories_{scenario}.png`` and ``metrics.png`` into ``out``; returns the paths."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    table = markdown_table(results)
    paths = {"md": out / "benchmark.md", "csv": out / "benchmark.csv", "json": out / "benchmark.json"}
    paths["md"].write_text((header + "\n\n" if header else "") + table + "\n", "utf-8")
    flat = rows(results)
    with open(paths["csv"], "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=list(flat[0]) if flat else ["scenario"])
        writer.writeheader()
        writer.writerows(flat)
    paths["json"].write_text(json.dumps(flat, indent=1) + "\n", "utf-8")
    if figures:
        paths.update(plot(results, out))
    return paths


# --- figures -------------------------------------------------------------------------------------
def plot(results: dict[str, dict[str, Evaluation]], out: Path) -> dict[str, Path]:
    """A representative trajectory per controller and scenario (the first seed: the same start
    for every controller), and a bar chart of the metrics with 95 % CI error bars."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths: dict[str, Path] = {}
    deg = 180.0 / math.pi
    for scenario, by_policy in results.items():
        if not by_policy:
            continue
        fig, axes = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
        any_traj = next(iter(by_policy.values())).trajectories
        for spec, ev in by_policy.items():
            ep = ev.trajectories.episode(0)
            t = ep["time"]
            axes[0].plot(t, ev.trajectories.target_depth + ep["depth_error"], label=spec)
            axes[1].plot(t, ep["alpha"] * deg, label=spec)
            axes[2].plot(t, ep["theta"] * deg, label=spec)
            axes[3].step(t, ep["rudder_command"] * deg, where="post", label=spec)
        t_end = any_traj.time()[-1]
        axes[0].axhline(any_traj.target_depth, color="k", ls="--", lw=0.8, label="target")
        axes[0].invert_yaxis()
        axes[0].set_ylabel("depth h (m, down)")
        a_s = any_traj.alpha_limit * deg
        for sign in (1, -1):
            axes[1].axhline(sign * a_s, color="r", ls="--", lw=0.8)
        axes[1].set_ylabel("α (deg), ±α_S dashed")
        axes[2].set_ylabel("θ (deg)")
        axes[3].set_ylabel("rudder command k_c (deg)")
        axes[3].set_xlabel("time (s)")
        axes[3].set_xlim(0.0, t_end)
        axes[0].legend(fontsize=7, ncol=3)
        seed0 = any_traj.seeds[0]
        fig.suptitle(f"SupercavDepth-v0, scenario {scenario!r}, episode seed {seed0}")
        fig.tight_layout()
        path = out / f"trajectories_{scenario}.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        paths[f"trajectories_{scenario}"] = path

    shown = (("rms_depth_error", "RMS depth error (m)", True),
             ("worst_alpha_ratio", "worst α/α_S", True),
             ("rudder_tv_per_s", "rudder TV (rad/s)", True),
             ("alpha_limit_rate", "α-limit rate", False))
    scenarios = [s for s in results if results[s]]
    specs = list(dict.fromkeys(spec for s in scenarios for spec in results[s]))
    fig, axes = plt.subplots(len(shown), 1, figsize=(10, 2.6 * len(shown)))
    width = 0.8 / max(len(specs), 1)
    x = np.arange(len(scenarios))
    for ax, (name, title, log) in zip(axes, shown):
        for j, spec in enumerate(specs):
            means = [results[s][spec].summary[f"{name}_mean"] if spec in results[s] else np.nan
                     for s in scenarios]
            ci = [results[s][spec].summary[f"{name}_ci95"] if spec in results[s] else 0.0
                  for s in scenarios]
            ax.bar(x + (j - (len(specs) - 1) / 2) * width, means, width, yerr=ci, label=spec,
                   capsize=2)
        if log:
            ax.set_yscale("log")
        if name == "worst_alpha_ratio":
            ax.axhline(1.0, color="r", ls="--", lw=0.8)
        ax.set_ylabel(title)
        ax.set_xticks(x, scenarios)
    axes[0].legend(fontsize=7, ncol=3)
    fig.suptitle("Benchmark metrics: mean over episodes, 95 % CI")
    fig.tight_layout()
    path = out / "metrics.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    paths["metrics"] = path
    return paths


def benchmark(out: str | Path = "runs/benchmark", episodes: int = BENCHMARK_EPISODES,
              seed: int = BENCHMARK_SEED, policies: Sequence[str] = BENCHMARK_POLICIES,
              scenarios: Sequence[str] | None = None, figures: bool = True,
              verbose: bool = True) -> dict[str, dict[str, Evaluation]]:
    """Run the standard benchmark and write its outputs into ``out`` (see `write_outputs`)."""
    start = time.perf_counter()
    results = run_benchmark(policies, scenarios, episodes, seed)
    runtime = time.perf_counter() - start
    header = (f"SupercavDepth-v0 benchmark: {episodes} episodes per scenario (seeds {seed}.."
              f"{seed + episodes - 1}), deterministic actions; mean ± 95 % CI half-width. "
              f"Episodes ran in {runtime:.1f} s.")
    write_outputs(results, out, figures=figures, header=header)
    if verbose:
        print(header + "\n")
        print(markdown_table(results))
        print(f"\nwritten to {Path(out)}/ (benchmark.md, .csv, .json"
              f"{', trajectories_*.png, metrics.png' if figures else ''})")
    return results


__all__ = ["SCENARIOS", "METRIC_NAMES", "benchmark", "markdown_table", "run_benchmark",
           "scenario_kwargs", "standard_scenarios"]
