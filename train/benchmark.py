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
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from supercav_env import ENV_ID, ENV_KWARGS, SCENARIO_IDS

from .evaluation import METRIC_NAMES, Evaluation, evaluate
from .policies import AGENTS_DIR, POLICY_SPECS, SHIPPED, load_agent, load_policy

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


# --- across training seeds -----------------------------------------------------------------------
SEEDS_DIR = AGENTS_DIR / "seeds"
"""Agents of each shipped recipe, one per training seed: ``seeds/{algo}_s{seed}/`` (20 ms) and
``seeds/{algo}_{ms}ms_s{seed}/`` (another control period), trimmed run folders as the shipped
agents'. The benchmark evaluates them; it never trains."""
SEED_REFERENCE = "pid"
"""The controller each seed's agent is paired against (per episode, RMS depth error)."""


def seed_agents(algo: str, control_period: float, seeds_dir: str | Path = SEEDS_DIR
                ) -> list[tuple[int, Path]]:
    """(training seed, folder) of the per-seed agents of ``algo`` trained at ``control_period``
    (s), in seed order."""
    import re

    from supercav_env.params import CONTROL_PERIOD

    from .policies import _training_period
    seeds_dir = Path(seeds_dir)
    tag = algo if abs(control_period - CONTROL_PERIOD) < 1e-12 \
        else f"{algo}_{round(control_period * 1000)}ms"
    found = []
    for folder in seeds_dir.glob(f"{tag}_s*") if seeds_dir.is_dir() else []:
        match = re.fullmatch(rf"{re.escape(tag)}_s(\d+)", folder.name)
        if match and (folder / "model.zip").is_file() \
                and abs(_training_period(folder) - control_period) < 1e-12:
            found.append((int(match[1]), folder))
    return sorted(found)


def paired_difference(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """Mean and 95 % half-width (normal, 1.96 σ/√n) of the per-episode difference a − b."""
    from .evaluation import CI95_Z
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    return float(d.mean()), CI95_Z * float(d.std()) / math.sqrt(d.size)


def run_across_seeds(
    algos: Sequence[str] = SHIPPED,
    scenarios: Sequence[str] | None = None,
    episodes: int = BENCHMARK_EPISODES,
    seed: int = BENCHMARK_SEED,
    results: dict[str, dict[str, Evaluation]] | None = None,
    seeds_dir: str | Path = SEEDS_DIR,
) -> list[dict[str, Any]]:
    """For each scenario and algorithm with per-seed agents (`seed_agents`, at the scenario's
    control period): each seed's benchmark mean RMS depth error, its paired difference against
    `SEED_REFERENCE` over the same episodes, its α-limit endings; and over seeds the mean with
    its 95 % Student-t interval (`train.sweep.seed_interval`) and the worst seed.

    ``results`` (`run_benchmark`'s) supplies the reference's and the shipped agent's evaluations
    where it has them (same episodes), so they are not run twice.
    """
    from .sweep import seed_interval

    scenarios = list(SCENARIOS) if scenarios is None else list(scenarios)
    rows = []
    for scenario in scenarios:
        kwargs = scenario_kwargs(scenario)
        period = float(gym.make(ENV_ID, **kwargs).unwrapped.control_period)
        have = (results or {}).get(scenario, {})
        reference = have.get(SEED_REFERENCE)
        for algo in algos:
            agents = seed_agents(algo, period, seeds_dir)
            if not agents:
                continue
            if reference is None:
                reference = evaluate(SEED_REFERENCE, episodes, seed, kwargs)
            ref_rms = reference.metrics["rms_depth_error"]
            per_seed = []
            for train_seed, folder in agents:
                ev = evaluate(load_agent(algo, folder, gym.make(ENV_ID, **kwargs)), episodes,
                              seed, kwargs)
                rms = ev.metrics["rms_depth_error"]
                diff, half = paired_difference(rms, ref_rms)
                endings = int(np.sum(ev.metrics["alpha_limit_rate"]))
                per_seed.append({"seed": train_seed, "rms": float(rms.mean()), "diff": diff,
                                 "diff_ci95": half, "alpha_endings": endings,
                                 "wins": bool(diff + half < 0 and endings == 0)})
            rms_mean, rms_half, _, _ = seed_interval([p["rms"] for p in per_seed])
            diff_mean, diff_half, _, _ = seed_interval([p["diff"] for p in per_seed])
            worst = max(per_seed, key=lambda p: p["rms"])
            shipped = have.get(algo)
            rows.append({
                "scenario": scenario, "controller": algo, "reference": SEED_REFERENCE,
                "episodes": episodes, "episode_seeds": f"{seed}..{seed + episodes - 1}",
                "n_seeds": len(per_seed), "seeds": [p["seed"] for p in per_seed],
                "rms_mean": rms_mean, "rms_ci95": rms_half,
                "worst_seed": worst["seed"], "worst_rms": worst["rms"],
                "diff_mean": diff_mean, "diff_ci95": diff_half,
                "reference_rms": float(ref_rms.mean()),
                "seeds_winning": sum(p["wins"] for p in per_seed),
                "alpha_endings": sum(p["alpha_endings"] for p in per_seed),
                "shipped_rms": None if shipped is None
                else float(shipped.summary["rms_depth_error_mean"]),
                "per_seed": per_seed,
            })
    return rows


def seeds_table(rows: Sequence[dict[str, Any]]) -> str:
    """Markdown: per scenario and algorithm, the RMS depth error over training seeds."""
    head = ["scenario", "controller", "seeds", "RMS (m), mean over seeds ± 95 % t",
            "worst seed: RMS (m)", "shipped agent: RMS (m)",
            "RMS − PID (m), mean over seeds ± 95 % t",
            "seeds beating PID (paired 95 %, no α-limit ending)", "α-limit endings, all seeds"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        shipped = "-" if r["shipped_rms"] is None else f"{r['shipped_rms']:.4f}"
        lines.append("| " + " | ".join([
            r["scenario"], r["controller"], ",".join(map(str, r["seeds"])),
            f"{r['rms_mean']:.4f} ± {r['rms_ci95']:.4f}",
            f"s{r['worst_seed']}: {r['worst_rms']:.4f}", shipped,
            f"{r['diff_mean']:+.4f} ± {r['diff_ci95']:.4f}",
            f"{r['seeds_winning']} of {r['n_seeds']}", str(r["alpha_endings"])]) + " |")
    return "\n".join(lines)


def per_seed_table(rows: Sequence[dict[str, Any]]) -> str:
    """Markdown: one line per scenario, algorithm and training seed."""
    head = ["scenario", "controller", "training seed", "RMS (m)", "RMS − PID (m) ± 95 %",
            "α-limit endings", "beats PID"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        for p in r["per_seed"]:
            lines.append("| " + " | ".join([
                r["scenario"], r["controller"], str(p["seed"]), f"{p['rms']:.4f}",
                f"{p['diff']:+.4f} ± {p['diff_ci95']:.4f}", str(p["alpha_endings"]),
                "yes" if p["wins"] else "no"]) + " |")
    return "\n".join(lines)


def benchmark(out: str | Path = "runs/benchmark", episodes: int = BENCHMARK_EPISODES,
              seed: int = BENCHMARK_SEED, policies: Sequence[str] = BENCHMARK_POLICIES,
              scenarios: Sequence[str] | None = None, figures: bool = True,
              verbose: bool = True, across_seeds: bool = True
              ) -> dict[str, dict[str, Evaluation]]:
    """Run the standard benchmark and write its outputs into ``out`` (see `write_outputs`);
    with ``across_seeds``, also the per-seed agents of the shipped algorithms in ``policies``
    (`run_across_seeds`) into ``seeds.md`` and ``seeds.json``."""
    start = time.perf_counter()
    results = run_benchmark(policies, scenarios, episodes, seed)
    runtime = time.perf_counter() - start
    header = (f"SupercavDepth-v0 benchmark: {episodes} episodes per scenario (seeds {seed}.."
              f"{seed + episodes - 1}), deterministic actions; mean ± 95 % CI half-width. "
              f"Episodes ran in {runtime:.1f} s.")
    write_outputs(results, out, figures=figures, header=header)
    seed_rows: list[dict[str, Any]] = []
    if across_seeds:
        algos = [p for p in policies if p in SHIPPED]
        seed_rows = run_across_seeds(algos, scenarios, episodes, seed, results)
        if seed_rows:
            seeds_header = (f"Across training seeds (`train/agents/seeds/`): each seed's agent "
                            f"on the benchmark's {episodes} episodes; RMS − {SEED_REFERENCE} "
                            f"paired per episode; ± is the 95 % Student-t interval over seeds.")
            Path(out, "seeds.md").write_text(
                f"{seeds_header}\n\n{seeds_table(seed_rows)}\n\n{per_seed_table(seed_rows)}\n",
                "utf-8")
            Path(out, "seeds.json").write_text(json.dumps(seed_rows, indent=1) + "\n", "utf-8")
    if verbose:
        print(header + "\n")
        print(markdown_table(results))
        if seed_rows:
            print("\n" + seeds_header + "\n")
            print(seeds_table(seed_rows))
        print(f"\nwritten to {Path(out)}/ (benchmark.md, .csv, .json"
              f"{', seeds.md, seeds.json' if seed_rows else ''}"
              f"{', trajectories_*.png, metrics.png' if figures else ''})")
    return results


__all__ = ["SCENARIOS", "METRIC_NAMES", "SEEDS_DIR", "benchmark", "markdown_table",
           "per_seed_table", "run_across_seeds", "run_benchmark", "scenario_kwargs",
           "seed_agents", "seeds_table", "standard_scenarios"]
