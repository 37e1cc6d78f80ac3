"""Spontaneous fluctuations (seed Figs. 5–8): one MD trajectory; at ``tau_start`` its particles
are coarse-grained into smooth fields (:mod:`confgas.analysis.coarse`) that start the nonlinear
PDE, run alongside the MD continuation; the linear theory starts from the same k_min amplitudes.

Scene table ``[spontaneous]`` (with ``[model] alpha`` and ``[initial] delta_star0``)::

    N = 2000  density = 0.05  seed = 1      the MD trajectory (seed Sec. 4: alpha = 0.7)
    tau_max = 150  sample_every = 0.5
    tau_start = 10                           where the PDE and the linear theory start
    harmonics = 3                            coarse-graining keeps |k| <= harmonics * k_min
    snapshots = [40, 80]                     tau of side-by-side MD particles / PDE density maps
    pde = {grid = [64, 64], scheme = "spectral", tolerance = 1e-7}   (32^2 under-resolves clusters)

Noise level: a mode of N particles fluctuates by ~2 sigma_f/sqrt(N) (sigma_f = 1 for rho and
theta, 1/sqrt 2 per velocity component); a description "follows" the MD while it stays within
twice that of the MD curve.
"""

import math

import h5py
import numpy as np

from ..theory import linear_modes
from . import compare_plots
from .coarse import coarse_grain
from .md_data import read_md, s_of_tau
from .modes import FIELDS
from .pde_data import pde_options, read_modes, resample

DEFAULTS = dict(N=2000, density=0.05, seed=1, tau_max=150.0, sample_every=0.5, tau_start=10.0, harmonics=3,
                snapshots=[],
                pde=dict(grid=[64, 64], scheme="spectral", solver="runge-kutta", tolerance=1e-7))
SIGMA = np.array([1.0, 1 / math.sqrt(2), 1 / math.sqrt(2), 1.0])   # per-particle spread of each field


def run_md(sec, alpha, delta_star0, outdir):
    from .tasks import md_task

    scene = {"md": dict(N=sec["N"], density=sec["density"], T0=1.0, alpha=alpha, delta_star0=delta_star0,
                        seed=sec["seed"], tau_max=sec["tau_max"], sample_every=sec["sample_every"],
                        snapshots=[sec["tau_start"], *sec["snapshots"]], checkpoint_every=sec["tau_max"])}
    path = outdir / "md" / "md.h5"
    return path if path.exists() else md_task(outdir / "md", scene=scene)


def start_fields(md_path, sec, box_l):
    """Coarse-grained fields at tau_start, the MD temperature there and its Delta*."""
    with h5py.File(md_path, "r") as h5:
        pos = h5["particles/all/position/value"][0]
        vel = h5["particles/all/velocity/value"][0]
        box = float(h5["particles/all/box/edges"][0])
        delta = float(h5["parameters"].attrs["delta"])
    fields = coarse_grain(pos, vel, box, sec["pde"]["grid"], sec["harmonics"])
    temperature = 0.5 * np.mean(np.sum(vel**2, axis=1))
    return fields, delta / math.sqrt(2 * temperature)


def run_spontaneous(sec, alpha, delta_star0, h5, outdir, name):
    """Run MD, PDE and linear theory; write ``compare/spontaneous/``, a figure and a table."""
    from ..pde.run import run_scene as pde_run_scene   # imported only when a scene compares with the PDE

    sec = {**DEFAULTS, **sec, "pde": {**DEFAULTS["pde"], **sec.get("pde", {})}}
    md_path = run_md(sec, alpha, delta_star0, outdir)
    md = read_md(md_path)
    box_l = md.box * sec["density"]                 # box in units l = 1/n
    k = 2 * math.pi / box_l
    fields, d_start = start_fields(md_path, sec, box_l)
    after = md.tau >= sec["tau_start"] - 1e-9
    tau = md.tau[after]
    s = s_of_tau(alpha, d_start, tau - tau[0])
    (outdir / "pde").mkdir(parents=True, exist_ok=True)
    npz = outdir / "pde" / "start_fields.npz"
    np.savez(npz, **dict(zip(("rho", "w_x", "w_y", "theta"), fields)))
    interval = min(0.25, s[-1] / 200)
    cfg = dict(alpha=alpha, delta_star0=d_start, t_end=float(s[-1]), box=[box_l, box_l], fields=str(npz),
               track=[[k, 0.0], [0.0, k]], sample_interval=interval, progress=False,
               snapshot_every=max(1, int(s[-1] / interval) // 100) if sec["snapshots"] else 0,
               **pde_options(sec["pde"], "spontaneous"))
    pde_path = pde_run_scene({"pde": cfg}, outdir / "pde")
    s_pde, pde_raw = read_modes(pde_path)
    results, rows = {}, []
    noise = 2 * 2 * SIGMA / math.sqrt(sec["N"])      # twice the single-mode noise level
    grp = h5.create_group("compare/spontaneous")
    for j, direction in enumerate("xy"):
        md_modes = md.modes(direction)[after]
        pde = resample(s, s_pde, pde_raw[:, j])
        lin = linear_modes(alpha, d_start, k, s, **dict(zip(FIELDS, md_modes[0])))
        linear = np.stack([getattr(lin, f) for f in FIELDS], axis=-1)
        results[direction] = {"md": md_modes, "pde": pde, "linear": linear}
        sub = grp.create_group(f"k_{direction}")
        for key, value in results[direction].items():
            sub[key] = value
        for other in ("pde", "linear"):
            dev = np.abs(results[direction][other] - md_modes) > noise
            first = [float(s[np.argmax(d)]) if d.any() else math.inf for d in dev.T]
            rms = np.sqrt(np.mean(np.abs(results[direction][other] - md_modes) ** 2, axis=0))
            sub[f"first_departure_{other}"] = first
            sub[f"rms_{other}"] = rms
            rows.append((direction, other, first, rms))
    grp["s"], grp["tau"] = s, tau
    grp.attrs.update(alpha=alpha, delta_star_start=d_start, tau_start=sec["tau_start"], k=k, N=sec["N"],
                     harmonics=sec["harmonics"], noise_threshold=noise, fields=",".join(FIELDS))
    fig = outdir / f"{name}_spontaneous.png"
    compare_plots.plot_spontaneous(s, tau, results, noise, fig, title=(
        f"alpha={alpha}, N={sec['N']}, PDE and linear theory from the MD at tau={sec['tau_start']:g} "
        f"(Delta*={d_start:.3g}), k_min={k:.4g}"))
    (outdir / f"{name}_spontaneous.md").write_text(compare_plots.departure_markdown(rows, noise))
    if not sec["snapshots"]:
        return [fig]
    maps = outdir / f"{name}_snapshots.png"
    with h5py.File(md_path, "r") as fm, h5py.File(pde_path, "r") as fp:
        positions = fm["particles/all/position/value"][1:]
        s_maps = np.interp(sec["snapshots"], tau, s)
        times = fp["pde/fields/time"][()]
        pick = [int(np.argmin(np.abs(times - x))) for x in s_maps]
        density = [1 + fp["pde/fields/value"][i, 0] for i in pick]
        compare_plots.plot_snapshots(positions, md.box, density, sec["snapshots"],
                                     [float(np.interp(times[i], s, tau)) for i in pick], maps)
    return [fig, maps]
