"""Compiled numerical kernels: the one place that decides how they are compiled.

The time-step loop calls a few scalar-loop functions (the contact law, the
condensed update, the recorder's gather) several times per step; numba
compiles them to machine code and caches the result on disk (``cache=True``, in
:func:`cache_dir`, one folder per version of the sources), so that only the first process
on a machine compiles them.  Without numba the
same functions run as plain Python, slower.
"""

from __future__ import annotations

import hashlib
import logging
import os
import tempfile
from pathlib import Path

log = logging.getLogger(__name__)

_KERNELS: list = []


def source_stamp() -> str:
    """A hash of the package's sources.  numba's cache checks only the file of the kernel it
    compiled, while a kernel inlines the kernels it calls from other files: a cache per
    stamp keeps a changed callee from running in an old copy of its caller."""
    digest = hashlib.sha256()
    for path in sorted(Path(__file__).parent.rglob("*.py")):
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def cache_dir() -> Path | None:
    """numba's cache of this version of the sources: ``$NUMBA_CACHE_DIR`` or
    ``$EXUTRACK_CACHE/numba`` (default ``~/.cache/exutrack/numba``), then the
    :func:`source_stamp`; None where it cannot be written (numba's own place then)."""
    base = os.environ.get("NUMBA_CACHE_DIR") or Path(
        os.environ.get("EXUTRACK_CACHE", Path.home() / ".cache" / "exutrack")) / "numba"
    path = Path(base) / source_stamp()
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
    except OSError:
        return None
    return path


def _configure(numba) -> None:
    """Point numba's cache at :func:`cache_dir`, once, before the first kernel."""
    if _KERNELS:
        return
    path = cache_dir()
    if path is not None:
        numba.config.CACHE_DIR = str(path)


def compiled(fn):
    """``fn`` compiled by numba (nopython, no GIL, cached on disk), or ``fn`` itself."""
    try:
        import numba
        from numba import njit
    except ImportError:  # pragma: no cover - numba is a dependency; plain Python still works
        return fn
    _configure(numba)
    kernel = njit(cache=True, nogil=True)(fn)
    _KERNELS.append(kernel)
    return kernel


def cached() -> bool:
    """Whether every kernel loaded so far has a compiled copy in numba's disk cache."""
    for kernel in _KERNELS:
        cache = getattr(kernel, "_cache", None)
        index = getattr(getattr(cache, "_cache_file", None), "_index_path", None)
        if index is None or not Path(index).is_file():
            return False
    return True


def announce_compilation() -> None:
    """Log, at INFO level, that the kernels are about to compile (first run on a machine)."""
    if not cached():
        log.info("compiling the numerical kernels (first run only; about 10 s)")
