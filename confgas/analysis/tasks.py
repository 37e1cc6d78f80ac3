"""Task functions for :func:`confgas.analysis.executor.run_tasks` (top level, so they pickle).

Each writes its own file below ``outdir`` and returns its path.  (A sweep point's task is
:func:`confgas.analysis.sweep.point_task`.)
"""


def md_task(outdir, *, scene):
    """One MD run of a scene dict (e.g. one seed of an ensemble) -> ``outdir/md.h5``."""
    from ..md.scene import run_scene

    return run_scene(scene, outdir, progress=False)
