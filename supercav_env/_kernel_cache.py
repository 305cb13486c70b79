"""Keep numba's on-disk cache of the compiled kernels consistent across edits of their modules.

numba checks a cached kernel (``cache=True``) against its own source file only, so a kernel
that calls one of another module (``task.step_one_kernel`` calls ``dynamics._physics_one``; the
vector env's ``_fast_step`` calls both modules) would keep running the old code after an edit
there. The contents of the kernel modules, hashed, stamp the cache in ``__pycache__``; when the
stamp differs, the compiled kernels there are dropped and recompile at first use. (With
``NUMBA_CACHE_DIR`` set, numba caches elsewhere and this does nothing.)
"""

from __future__ import annotations

import hashlib
from pathlib import Path

KERNEL_MODULES = ("dynamics.py", "task.py", "vector.py")


def drop_stale(package: Path | None = None) -> None:
    """Drop the package's compiled kernels (``package``: its folder, default this one's) if any
    kernel module changed since they were made."""
    here = Path(__file__).parent if package is None else package
    digest = hashlib.sha256(b"".join((here / name).read_bytes() for name in KERNEL_MODULES))
    cache = here / "__pycache__"
    stamp = cache / "kernels.sha256"
    try:
        if stamp.read_text(encoding="ascii") == digest.hexdigest():
            return
    except OSError:
        pass
    try:
        cache.mkdir(exist_ok=True)
        for compiled in (*cache.glob("*.nbi"), *cache.glob("*.nbc")):
            compiled.unlink()
        stamp.write_text(digest.hexdigest(), encoding="ascii")
    except OSError:  # a read-only install: nobody edits it, nothing goes stale
        pass
