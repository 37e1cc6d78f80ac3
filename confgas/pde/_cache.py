"""Invalidate stale Numba caches of the PDE kernels.

Numba's on-disk cache checks only the source file of the cached function itself, but a kernel
embeds the functions it calls (:mod:`.equations`, :mod:`confgas.theory.lookup`, ...).  So on
import we hash the sources of every module the kernels depend on and, if the hash differs from
the one stored next to the cache files, delete this package's cache files before any kernel
loads (they are then recompiled once, ~5 s).
"""

import hashlib
from pathlib import Path

_HERE = Path(__file__).parent
_SOURCES = [_HERE / f"{m}.py" for m in ("equations", "fd", "spectral", "imex", "reference")] + [
    _HERE.parent / "theory" / f"{m}.py" for m in ("lookup", "closed_forms", "normal_solutions")]
STAMP = "confgas_pde_sources.sha1"


def sources_hash() -> str:
    h = hashlib.sha1()
    for path in _SOURCES:
        h.update(path.read_bytes())
    return h.hexdigest()


def refresh(dispatchers) -> list[Path]:
    """Delete the cache files of this package's modules where the stamp is stale; return them."""
    digest = sources_hash()
    removed = []
    for cache_dir in {Path(d._cache._cache_path) for d in dispatchers}:
        stamp = cache_dir / STAMP
        if stamp.exists() and stamp.read_text() == digest:
            continue
        for src in _SOURCES[:5]:
            for pattern in (f"{src.stem}.*.nbi", f"{src.stem}.*.nbc"):
                for f in cache_dir.glob(pattern):
                    f.unlink(missing_ok=True)
                    removed.append(f)
        try:
            cache_dir.mkdir(parents=True, exist_ok=True)
            stamp.write_text(digest)
        except OSError:
            pass   # read-only cache: Numba falls back to compiling in memory
    return removed
