"""The RL-library compatibility tests: each module builds one library's own wrappers around
SupercavDepth-v0 and runs a few hundred steps through them (docs/compatibility.md).

They carry the ``compat`` marker, which the default run deselects (the libraries' imports
alone take tens of seconds); run them with ``python -m pytest tests/compat -m compat`` after
``pip install torch==2.13.0 -e '.[test,compat]'``. Each module skips when its library is absent.
"""

from __future__ import annotations

import pytest
import torch

import supercav_env  # noqa: F401  (registers SupercavDepth-v0)


@pytest.fixture(autouse=True)
def _one_thread():
    # The machine's cores are shared: one intra-op thread keeps each test a single core's load.
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)
