"""The compiled kernels: cached on disk, and the first-run note while they compile."""

import os
import subprocess
import sys
from pathlib import Path

CODE = ("import exutrack.solve, exutrack.kernels as k; "
        "print(len(k._KERNELS), k.cached())")


def run(env):
    out = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True,
                         timeout=300, env=env)
    assert out.returncode == 0, out.stderr
    n, cached = out.stdout.split()
    return int(n), cached == "True"


def test_kernels_are_cached_on_disk_and_an_empty_cache_is_noticed(tmp_path, smooth_run):
    """After a run (the session's smooth run) every kernel is in numba's disk cache, so a
    new process, a sweep worker say, loads them instead of compiling; with an empty cache
    directory the first-run note is due."""
    n, cached = run(dict(os.environ))
    assert n >= 4 and cached
    n_empty, cached_empty = run({**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)})
    assert n_empty == n and not cached_empty


def test_the_cache_is_kept_per_version_of_the_sources(tmp_path):
    """numba checks only a kernel's own file, and a kernel inlines the kernels it calls from
    other files: the cache sits in a folder named by a hash of all the package's sources,
    under ``$NUMBA_CACHE_DIR`` when it is set, and a changed source changes the hash."""
    from exutrack import kernels

    code = ("import numba, exutrack.contact, exutrack.kernels as k; "
            "print(numba.config.CACHE_DIR, k.source_stamp())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300, env={**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)})
    assert out.returncode == 0, out.stderr
    where, stamp = out.stdout.split()
    assert where == str(tmp_path / stamp) and stamp == kernels.source_stamp()
    package = tmp_path / "copy"
    package.mkdir()
    for name in ("kernels.py", "contact.py"):
        (package / name).write_text((Path(kernels.__file__).parent / name).read_text())
    before = _stamp_of(package)
    (package / "contact.py").write_text((package / "contact.py").read_text() + "\n# changed\n")
    assert _stamp_of(package) != before


def _stamp_of(folder: Path) -> str:
    """source_stamp() of a kernels.py copied into ``folder``."""
    code = ("import sys; sys.path.insert(0, sys.argv[1]); import kernels; "
            "print(kernels.source_stamp())")
    out = subprocess.run([sys.executable, "-c", code, str(folder)], capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()
