"""The paper's Section 4 scenario, end to end with the sign-switching law."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from baselines import paper_scenario
from supercav_env.params import DEG, VehicleParams


def test_paper_scenario_runs_and_writes_figures(tmp_path: Path, capsys) -> None:
    paper_scenario.main(["--out", str(tmp_path)])
    for name in ("fig10_speed_range.png", "fig11_alpha_theta.png"):
        assert (tmp_path / name).stat().st_size > 10_000
    printed = capsys.readouterr().out
    assert "constant speed" in printed and "varying speed" in printed


def test_paper_scenario_constant_speed_stays_inside_alpha_limit() -> None:
    """240 ms sampling, booster ramp, Δk = 1°: α stays within α_S (peak 0.60 α_S here)."""
    r = paper_scenario.run(VehicleParams(), 1.0 * DEG)
    assert r["termination"] is None and r["time"][-1] >= 4.0
    assert r["alpha_peak"].max() < 0.7 * VehicleParams().alpha_limit
    np.testing.assert_array_equal(r["speed"], 200.0)
