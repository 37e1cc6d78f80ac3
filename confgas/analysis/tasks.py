"""Task functions for :func:`confgas.analysis.executor.run_tasks` (top level, so they pickle).

Each writes its own file below ``outdir`` and returns its path.
"""

import numpy as np

from ..io import atomic_h5, write_parameters


def linear_task(outdir, *, alpha, delta_star0, k, s_max, samples, **amplitudes):
    """Linear modes for one (alpha, Delta*(0), k, amplitudes) point -> ``outdir/linear.h5``."""
    from ..theory import linear_modes

    s = np.linspace(0.0, s_max, samples)
    amps = {f: complex(*v) if isinstance(v, (list, tuple)) else complex(v) for f, v in amplitudes.items()}
    m = linear_modes(alpha, delta_star0, k, s, **amps)
    path = outdir / "linear.h5"
    with atomic_h5(path) as h5:
        write_parameters(h5, dict(alpha=alpha, delta_star0=delta_star0, k=k, s_max=s_max, samples=samples,
                                  amplitudes={f: [v.real, v.imag] for f, v in amps.items()}))
        for f in ("s", "delta_star", "rho", "w_par", "w_perp", "theta"):
            h5[f"theory/linear/{f}"] = getattr(m, f)
    return path


def md_task(outdir, *, scene):
    """One MD run of a scene dict (e.g. one seed of an ensemble) -> ``outdir/md.h5``."""
    from ..md.scene import run_scene

    return run_scene(scene, outdir, progress=False)


def scene_task(outdir, *, scene):
    """One full scene run (e.g. one point of a sweep) -> ``outdir/run.h5``."""
    from .scene import run_scene

    return run_scene(scene, outdir) / "run.h5"
