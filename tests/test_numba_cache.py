"""numba_cache.refresh drops a kernel's cache when a source it embeds changes."""

import importlib.util
import sys

from confgas.numba_cache import refresh


def load(path, name):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def test_stale_cache_is_removed(tmp_path):
    dep = tmp_path / "dep.py"
    dep.write_text("SCALE = 2.0\n")
    src = tmp_path / "kern.py"
    src.write_text("from numba import njit\n\n@njit(cache=True)\ndef f(x):\n    return 3.0 * x\n")
    kern = load(src, "confgas_test_kern")
    assert refresh([kern.f], [dep]) == []          # nothing cached yet: only the stamp is written
    assert kern.f(1.0) == 3.0                       # compiles and writes the cache
    assert refresh([kern.f], [dep]) == []           # sources unchanged: cache kept
    dep.write_text("SCALE = 5.0\n")
    removed = refresh([kern.f], [dep])
    assert removed and all(p.stem.startswith("kern.") for p in removed)
    assert refresh([kern.f], [dep]) == []           # stamp updated
