"""Default gains of the baselines, read from ``gains.json`` beside this module.

``gains.json`` is written by the tuner, ``python -m baselines.tune`` (see `baselines.tune` for the
search, the seeds and the objective); each entry records, beside the gains, the command, date,
runtime and the objective values on the training and the held-out seeds that produced it.
Units: delta_k rad; k_p rad/m; t_d rad·s/m (PID) or rad/rad of θ (SignSwitchingPID); k_i
rad/(m·s).
"""

from __future__ import annotations

import functools
import json
from pathlib import Path
from typing import Any

GAINS_FILE = Path(__file__).with_name("gains.json")


@functools.lru_cache(maxsize=1)
def load_gains_file() -> dict[str, Any]:
    """The parsed ``gains.json``: {controller name: {"gains": {...}, "provenance": {...}}}."""
    try:
        text = GAINS_FILE.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FileNotFoundError(
            f"{GAINS_FILE} is missing; regenerate it with `python -m baselines.tune`") from None
    return json.loads(text)


def default_gains(controller: str) -> dict[str, float]:
    """The tuned default gains of ``controller`` ("SignSwitchingPID", "PID" or "PI")."""
    table = load_gains_file()
    if controller not in table:
        raise KeyError(f"{GAINS_FILE} has no entry {controller!r}; it holds {sorted(table)}")
    return {k: float(v) for k, v in table[controller]["gains"].items()}
