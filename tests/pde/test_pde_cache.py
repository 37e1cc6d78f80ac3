"""Stale Numba caches of the PDE kernels are removed when a dependency's source changes."""

from types import SimpleNamespace

from confgas.pde import _cache


def test_stale_cache_files_are_removed(tmp_path):
    fake = SimpleNamespace(_cache=SimpleNamespace(_cache_path=str(tmp_path)))
    ours, theirs = tmp_path / "fd.rhs-20.py312.nbi", tmp_path / "lookup.coefficients-88.py312.nbi"
    ours.write_text("x")
    theirs.write_text("x")
    (tmp_path / _cache.STAMP).write_text("an old hash")
    assert _cache.refresh([fake]) == [ours]
    assert not ours.exists() and theirs.exists()
    assert (tmp_path / _cache.STAMP).read_text() == _cache.sources_hash()
    ours.write_text("x")
    assert _cache.refresh([fake]) == [] and ours.exists()   # up to date: kept
