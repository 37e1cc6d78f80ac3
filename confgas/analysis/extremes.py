"""The stiff / extreme-case matrix: each case runs to its end or stops with a clear error.

A case is ``(component, description, function)``; the function takes an output folder and
returns ``(steps, note)``.  :func:`run_matrix` records for each case its status — ``ran``,
``stopped`` (a :class:`~confgas.errors.UnphysicalStateError` or ``ValueError``: the clear error
the package promises, with its message) or ``CRASHED`` (anything else: a bug) — its steps and
wall time.
"""

import math
import time
from pathlib import Path

import h5py
import numpy as np

from ..errors import UnphysicalStateError


def _linear(alpha, d0, k):
    def case(_):
        from ..theory import linear_modes

        m = linear_modes(alpha, d0, k, np.linspace(0, 50, 11), rho=1e-3, w_par=1e-3, w_perp=1e-3, theta=-1e-3)
        finite = all(np.all(np.isfinite(getattr(m, f))) for f in ("rho", "w_par", "w_perp", "theta"))
        if not finite:
            raise RuntimeError("non-finite linear modes")
        return None, f"|w_perp(50)| = {abs(m.w_perp[-1]):.3g}"
    return case


def _pde(alpha, d0, k, t_end, amplitude=1e-4, modes=None, **options):
    def case(outdir):
        from ..pde.run import run_scene

        mode_list = modes or [dict(k=k, rho=amplitude, w_par=amplitude, w_perp=amplitude, theta=-amplitude)]
        cfg = dict(alpha=alpha, delta_star0=d0, t_end=t_end, modes=mode_list, progress=False,
                   sample_interval=t_end / 10, **options)
        path = run_scene({"pde": cfg}, outdir)
        with h5py.File(path, "r") as h5:
            steps = int(h5["pde"].attrs["steps"])
            amp = np.abs(h5["pde/modes/value"][-1, 0]).max()
        return steps, f"max |mode| at the end = {amp:.3g}"
    return case


def _md(n, alpha, delta_star0, tau, **mode):
    def case(outdir):
        from ..md.scene import run_scene

        md = dict(N=n, density=0.05, alpha=alpha, delta_star0=delta_star0, tau_max=tau, sample_every=tau / 10,
                  checkpoint_every=0)
        if mode:
            md["mode"] = mode
        path = run_scene({"md": md}, outdir, progress=False)
        with h5py.File(path, "r") as h5:
            temp = h5["observables/temperature/value"][-1]
        return int(round(tau * n / 2)), f"T(tau_max)/T(0) = {temp:.3g}"   # T0 = 1
    return case


def _md_started(seed, grid, t_end, solver="runge-kutta", **options):
    """The PDE from the coarse-grained MD of ``compare_spontaneous`` (seed Sec. 4, alpha = 0.7) at
    tau = 10 (the MD runs to tau = 10.5 only); ``options``: of :class:`~confgas.pde.ConfinedGasPDE`."""
    def case(outdir):
        from ..pde import ConfinedGasPDE, initial, make_grid
        from ..pde.run import run
        from . import spontaneous as sp
        from .md_data import read_md

        outdir = Path(outdir)
        sec = {**sp.DEFAULTS, "seed": seed, "tau_max": 10.5, "pde": {"grid": grid}}
        md_path = sp.run_md(sec, 0.7, sp.SEED_DELTA_STAR, outdir)
        box_l = read_md(md_path).box * sec["density"]
        fields, d_start = sp.start_fields(md_path, sec, box_l)
        pde = ConfinedGasPDE(0.7, d_start, **options)
        mesh = make_grid([box_l, box_l], grid)
        _, _, info = run(pde, initial.from_primitives(mesh, *fields), t_end, outdir / "pde.h5", progress=False,
                         solver=solver, tolerance=1e-7, sample_interval=t_end / 10)
        return int(info["solver"]["steps"]), f"Delta*_H(0) = {d_start:.3g}"
    return case


def _pde_bad_initial(outdir):
    from ..pde.run import run_scene

    run_scene({"pde": dict(alpha=0.8, delta_star0=1e-3, t_end=1.0, modes=[dict(k=0.2, rho=1.5)],
                           progress=False)}, outdir)
    return None, "should not get here"


def _md_overlap(_):
    from ..md import EDMD

    EDMD(np.array([[1.0, 1.0], [1.5, 1.0]]), np.zeros((2, 2)), box=10.0, alpha=0.9, delta=0.1)
    return None, "should not get here"


# issue 9: a new user's cooling state at alpha = 0.7 whose shear flow turns hypersonic as T_H falls
COLD_FRONT = [dict(k=[0.2, 0.0], rho=0.2, w_perp=0.2)]


def cases(quick=False):
    """The matrix: theory extremes, the PDE's stiff cases, MD extremes and bad input."""
    from .spontaneous import SEED_DELTA_STAR  # the seed's MD (Sec. 4); imported with the cases
    out = []
    for alpha in (0.3, 0.6, 0.99, 1.0):
        for d0 in (1e-8, 2.0):
            for k in (1e-3, 2.0):
                out.append(("linear", f"alpha={alpha}, Delta*(0)={d0:g}, k={k:g}, s<=50", _linear(alpha, d0, k)))
    out += [
        ("pde", "alpha=0.99, Delta*(0)=1e-6, k=0.2, 16^2, s<=50", _pde(0.99, 1e-6, 0.2, 50.0, grid=[16, 16])),
        ("pde", "alpha=0.5, Delta*(0)=1, k=0.2, 16^2, s<=50", _pde(0.5, 1.0, 0.2, 50.0, grid=[16, 16])),
        ("pde", "alpha=0.5, Delta*(0)=1e-6, k=0.2, amplitude 1e-6, s<=15 (unstable HCS)",
         _pde(0.5, 1e-6, 0.2, 15.0, amplitude=1e-6, grid=[16, 16], tolerance=1e-13)),
        ("pde", "k=2, 32^2, IMEX, s<=20", _pde(0.9, 1e-3, 2.0, 20.0, amplitude=1e-5, grid=[32, 32], solver="imex",
                                               tolerance=1e-9)),
        ("pde", "seed MD run: alpha=0.7, Delta*(0)=7.07e-5, k=2 pi/200 l, s<=100",
         _pde(0.7, SEED_DELTA_STAR, 2 * math.pi / 10, 100.0, grid=[16, 16])),
        ("pde", "large amplitude 0.5: supersonic, no shock capturing", _pde(0.9, 1e-3, 0.2, 50.0, amplitude=0.5)),
        ("pde", "bad initial state: rho = -1.5 somewhere", _pde_bad_initial),
        ("pde", "cold front: alpha=0.7 cooling state, rho and w_perp modes 0.2, k=0.2, 16^2 spectral RK45, s<=30",
         _pde(0.7, SEED_DELTA_STAR, 0.2, 30.0, modes=COLD_FRONT, grid=[16, 16], solver="runge-kutta",
              tolerance=1e-7)),
        ("pde", "cold front on 16^2 weno ssp-rk3 (positivity-preserving; runs, where spectral stops), s<=30",
         _pde(0.7, SEED_DELTA_STAR, 0.2, 30.0, modes=COLD_FRONT, grid=[16, 16], scheme="weno")),
        ("md", "N=2000, alpha=1 (elastic), tau<=20", _md(2000, 1.0, 0.0, 20.0)),
        ("md", "N=2000, alpha=0.3, Delta=0: towards inelastic collapse", _md(2000, 0.3, 0.0, 400.0)),
        ("md", "N=2000, alpha=0.3, Delta*(0)=2 (cold start, heating)", _md(2000, 0.3, 2.0, 50.0)),
        ("md", "N=2000, alpha=0.7, imposed w_perp mode 0.5", _md(2000, 0.7, 7.07e-5, 20.0, field="w_perp",
                                                                   amplitude=0.5)),
        ("md", "overlapping disks", _md_overlap),
    ]
    if not quick:
        out += [("pde", "Fig. 4 on 128^2, IMEX, s<=20", _pde(0.9, 1e-3, 0.2, 20.0, grid=[128, 128], solver="imex",
                                                              tolerance=1e-9)),
                ("md", "N=1e5, alpha=0.7, tau<=2", _md(100_000, 0.7, 7.07e-5, 2.0)),
                ("pde", "large amplitude 0.5, shock-capturing scheme fv (~100 s)",
                 _pde(0.9, 1e-3, 0.2, 50.0, amplitude=0.5, scheme="fv")),
                ("pde", "cold front on 64^2 spectral RK45 (stops at s ~ 14: a trial stage undershoots T)",
                 _pde(0.7, SEED_DELTA_STAR, 0.2, 40.0, modes=COLD_FRONT, grid=[64, 64], solver="runge-kutta",
                      tolerance=1e-7)),
                ("pde", "MD seed 2 at tau=10 (compare_spontaneous), 32^2 spectral RK45, s<=20 (stops near s = 9.3; "
                 "~35 s)", _md_started(2, [32, 32], 20.0)),
                ("pde", "MD seed 2 at tau=10, 32^2 weno ssp-rk3, s<=20 (stops at the table limit: a cell at "
                 "T/T_H ~ 2e-5 at an under-resolved front; 64^2 runs through; ~25 s)",
                 _md_started(2, [32, 32], 20.0, solver="ssp-rk3", scheme="weno")),
                ("pde", "cold front on 32^2 fv (runs to s = 40, local Delta* <= 0.1; ~25 s)",
                 _pde(0.7, SEED_DELTA_STAR, 0.2, 40.0, modes=COLD_FRONT, grid=[32, 32], scheme="fv",
                      tolerance=1e-7))]
    return out


def run_matrix(outdir, quick=False):
    """Run every case below ``outdir``; return rows (component, case, status, message, steps, s)."""
    rows = []
    for i, (component, label, fn) in enumerate(cases(quick)):
        start = time.perf_counter()
        try:
            steps, note = fn(Path(outdir) / f"case{i:02d}")
            status, message = "ran", note
        except (UnphysicalStateError, ValueError) as err:
            steps, status, message = None, "stopped", str(err)
        except Exception as err:   # noqa: BLE001 - reported as a bug, the matrix goes on
            steps, status, message = None, "CRASHED", f"{type(err).__name__}: {err}"
        rows.append((component, label, status, message, steps, time.perf_counter() - start))
    return rows
