"""Task functions for :func:`confgas.analysis.executor.run_tasks` (top level, so they pickle).

Each writes its own file below ``outdir`` and returns its path.
"""


def md_task(outdir, *, scene):
    """One MD run of a scene dict (e.g. one seed of an ensemble) -> ``outdir/md.h5``."""
    from ..md.scene import run_scene

    return run_scene(scene, outdir, progress=False)


def scene_task(outdir, *, scene):
    """One full scene run (e.g. one point of a sweep) -> ``outdir/run.h5``."""
    from .scene import run_scene

    return run_scene(scene, outdir) / "run.h5"
