"""Keep Numba's on-disk caches consistent with every source a compiled kernel embeds.

Numba's cache checks only the source file of the cached function itself, but a kernel embeds the
jitted functions it calls and the module constants it reads, possibly from other files.
:func:`refresh` hashes all of those sources and, if the hash differs from the one stamped next
to the cache, deletes the cache files of the kernels' own modules before any of them loads (they
are then compiled once more).
"""

import hashlib
from pathlib import Path


def refresh(dispatchers, dependencies=()) -> list[Path]:
    """Drop stale cache files of ``dispatchers`` (``@njit(cache=True)`` functions, not yet
    called); ``dependencies`` are the other source files their code embeds.  Returns the files
    removed."""
    own = sorted({Path(d.py_func.__code__.co_filename) for d in dispatchers})
    digest = hashlib.sha1(b"".join(p.read_bytes() for p in [*own, *sorted(map(Path, dependencies))])).hexdigest()
    stamp_name = "confgas-" + "-".join(p.stem for p in own) + ".sha1"
    removed = []
    # ``_cache._cache_path`` is Numba's (private) cache locator, stable since 0.49; without it
    # (another Numba) the guard does nothing rather than fail the import
    paths = {getattr(getattr(d, "_cache", None), "_cache_path", None) for d in dispatchers}
    for cache_dir in {Path(p) for p in paths if p}:
        stamp = cache_dir / stamp_name
        if stamp.exists() and stamp.read_text() == digest:
            continue
        for src in own:
            for pattern in (f"{src.stem}.*.nbi", f"{src.stem}.*.nbc"):
                for f in cache_dir.glob(pattern):
                    f.unlink(missing_ok=True)
                    removed.append(f)
        try:
            cache_dir.mkdir(parents=True, exist_ok=True)
            stamp.write_text(digest)
        except OSError:
            pass   # read-only cache: Numba compiles in memory
    return removed
