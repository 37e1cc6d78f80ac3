"""Scenes, comparisons and reports: the top floor, where theory, PDE and MD meet."""

from .scene import load_scene, packaged_scenes, run_scene

__all__ = ["load_scene", "packaged_scenes", "run_scene"]
