"""Scenes, comparisons and reports: the top floor, where theory, PDE and MD meet."""

from ..lazy import attributes

_PUBLIC = {"load_scene": "scene", "packaged_scenes": "scene", "run_scene": "scene", "open_comparison": "compare_data"}
__all__ = sorted(_PUBLIC)
__getattr__ = attributes(__name__, _PUBLIC)   # imported on first use: --help loads no solver
