"""An MD ensemble as one labelled dataset: M seeds of one system, every low-k Fourier mode, sampled in tau.

Each seed is a task of the executor (local processes or Dask; a rerun reuses the finished members,
:mod:`confgas.reuse`): random disks at T = 1 with ``Delta = delta_star0 sqrt(2)`` (the seed's system by
default: alpha = 0.7, n = 0.05, N = 2000, Delta*(0) = 7.07e-5), run to ``tau_max`` collisions per
particle and sampled every ``sample_every``: the temperature and the canonical amplitudes (rho, w_par,
w_perp, theta) of every lattice mode with ``|k| <= k_max`` (:func:`confgas.md.spectra.lattice`, one
non-uniform FFT per sample, :func:`confgas.analysis.modes.particle_modes`).

Output ``md_ensemble.h5`` (HDF5 dimension scales, so the axes are labelled; :func:`read_ensemble` gives
an ``xarray.DataArray``): ``amplitudes`` (seed, tau, k, field, part) float64 with ``part`` = (re, im),
``temperature`` (seed, tau), and the scales ``seed``, ``tau``, ``k`` (index), ``field``, ``part``;
datasets ``k_vector`` (k, 2) in 1/l and ``m`` (k, 2) the lattice indices; attrs of the system.  Also
``md_ensemble.md`` (mean and spread of |w_perp| at k_min) and ``md_ensemble.png``.
"""

import json
import math
from pathlib import Path

import h5py
import numpy as np
from matplotlib.figure import Figure

from ..io import atomic_h5, labelled, scales, write_parameters, write_text_atomic
from ..params import check_alpha, check_hydrodynamic_box, check_int, check_positive, check_range, with_defaults
from .executor import Task, run_tasks
from .modes import FIELDS, particle_modes

DEFAULTS = dict(alpha=0.7, N=2000, density=0.05, delta_star0=7.0710678118654756e-05, seeds=32, tau_max=200.0,
                sample_every=0.5, k_max=1.0, executor="local", workers=None)
PARTS = ("re", "im")


def check(sec) -> dict:
    """Validated ``[md_ensemble]`` with defaults (ValueError naming the key)."""
    sec = with_defaults("md_ensemble", sec, DEFAULTS)
    check_alpha(sec["alpha"])
    check_int("md_ensemble.N", sec["N"], 16)
    check_int("md_ensemble.seeds", sec["seeds"], 2)
    check_range("md_ensemble.density", sec["density"], 0.0, 0.5, lo_open=True)
    check_hydrodynamic_box("md_ensemble", sec["N"], sec["density"])
    for key in ("delta_star0", "tau_max", "sample_every", "k_max"):
        check_positive(f"md_ensemble.{key}", sec[key])
    if sec["k_max"] < 2 * math.pi / math.sqrt(sec["N"] * sec["density"]):
        raise ValueError(f"md_ensemble.k_max = {sec['k_max']!r} is below k_min l = "
                         f"{2 * math.pi / math.sqrt(sec['N'] * sec['density']):.4g}: no mode to record")
    return sec


def lattice_modes(sec):
    """(m (K, 2) lattice indices, k (K, 2) in 1/l) of the modes with |k| <= k_max."""
    from ..md.spectra import lattice

    box_l = math.sqrt(sec["N"] * sec["density"])      # box in units l = 1/n
    m = lattice(box_l, sec["k_max"])
    return m, 2 * math.pi * m / box_l


def member_run(outdir, *, alpha, N, density, delta_star0, seed, tau_max, sample_every, k_max):
    """One seed: ``outdir/member.h5`` with tau (n,), temperature (n,), amplitudes (n, K, 4) complex."""
    from ..md import EDMD  # the MD kernels are compiled only when a scene needs them

    sec = dict(N=N, density=density, k_max=k_max)
    _, ks = lattice_modes(sec)
    sim = EDMD.random(N, density, T0=1.0, seed=seed, alpha=alpha, delta=delta_star0 * math.sqrt(2.0))
    length, n = 1 / density, int(round(tau_max / sample_every)) + 1
    step = max(1, int(round(sample_every * N / 2)))
    tau, temp, amps = np.empty(n), np.empty(n), np.empty((n, len(ks), 4), complex)
    for i in range(n):
        if i:
            sim.run(step)
        pos, vel = sim.state()
        tau[i], temp[i] = sim.tau, 0.5 * np.mean(np.sum(vel * vel, axis=1))
        amps[i] = particle_modes(pos, vel, sim.box, ks, length)
    path = Path(outdir) / "member.h5"
    with atomic_h5(path) as h5:
        h5.attrs.update(alpha=alpha, N=N, density=density, seed=seed)
        h5["tau"], h5["temperature"], h5["amplitudes"] = tau, temp, amps
    return path


def run_scene(scene, outdir) -> Path:
    """Run (or resume) the members and write the labelled ensemble; return its path."""
    sec = check(scene.get("md_ensemble", {}))
    folder = Path(outdir) / "md_ensemble"
    keys = ("alpha", "N", "density", "delta_star0", "tau_max", "sample_every", "k_max")
    tasks = [Task(f"seed{i}", member_run, folder / f"seed{i}", dict(seed=i, **{k: sec[k] for k in keys}),
                  expect="member.h5") for i in range(sec["seeds"])]
    outcomes = run_tasks(tasks, executor=sec["executor"], workers=sec["workers"], report=folder / "tasks.json")
    failed = [o for o in outcomes if o.status not in ("ok", "skipped")]
    if failed:
        raise RuntimeError(f"md_ensemble: {len(failed)} member(s) failed, first {failed[0].key}: {failed[0].error}")
    return write_ensemble(Path(outdir), sec, [Path(o.path) for o in outcomes], sum(o.seconds for o in outcomes))


def write_ensemble(outdir, sec, paths, seconds) -> Path:
    """``md_ensemble.h5`` of the module docstring from the member files, its table and figure."""
    m, ks = lattice_modes(sec)
    members = []
    for p in paths:
        with h5py.File(p, "r") as h5:   # every member has the same tau: the same collision counts
            tau = h5["tau"][()]
            members.append((h5["temperature"][()], h5["amplitudes"][()]))
    temps = np.stack([t for t, _ in members])
    amps = np.stack([a for _, a in members])                 # (seed, tau, k, field) complex
    path = outdir / "md_ensemble.h5"
    with atomic_h5(path) as h5:
        write_parameters(h5, {"scene": json.dumps(sec)})
        h5.attrs.update(run_time=seconds, **{k: sec[k] for k in ("alpha", "N", "density", "delta_star0")})
        ax = scales(h5, seed=np.arange(len(paths)), tau=tau, k=np.arange(len(ks)), field=list(FIELDS),
                    part=list(PARTS))
        labelled(h5, "amplitudes", np.stack([amps.real, amps.imag], axis=-1),
                 [ax[d] for d in ("seed", "tau", "k", "field", "part")])
        labelled(h5, "temperature", temps, [ax["seed"], ax["tau"]])
        h5["k_vector"], h5["m"] = ks, m
        h5["k_vector"].attrs["units"] = "1/l"
    _summary(outdir, sec, tau, amps, ks, seconds)
    return path


def read_ensemble(path):
    """The ensemble's amplitudes as an ``xarray.DataArray`` (seed, tau, k, field) complex, with coordinates
    and ``k_x``, ``k_y`` on the k axis (needs the optional xarray)."""
    import xarray as xr

    with h5py.File(path, "r") as h5:
        data = h5["amplitudes"][()]
        coords = {d: h5[d][()] for d in ("seed", "tau", "k")}
        coords["field"] = [f.decode() if isinstance(f, bytes) else f for f in h5["field"][()]]
        kv = h5["k_vector"][()]
    return xr.DataArray(data[..., 0] + 1j * data[..., 1], dims=("seed", "tau", "k", "field"),
                        coords={**coords, "k_x": ("k", kv[:, 0]), "k_y": ("k", kv[:, 1])}, name="amplitudes")


def _summary(outdir, sec, tau, amps, ks, seconds):
    """Mean and standard error over seeds of |w_perp| at k_min (x and y), every 10 collisions; the figure."""
    i_perp = FIELDS.index("w_perp")
    w = np.abs(amps[:, :, :2, i_perp])                        # the two k_min modes (lattice order: axes first)
    mean, se = w.mean(axis=0), w.std(axis=0, ddof=1) / math.sqrt(len(w))
    lines = [f"MD ensemble: {len(w)} seeds, alpha = {sec['alpha']}, N = {sec['N']}, n = {sec['density']}, "
             f"Delta*(0) = {sec['delta_star0']:.3g}; {len(ks)} modes with |k| <= {sec['k_max']:g}; task time "
             f"{seconds:.0f} s", "", "| tau | mean abs(w_perp), k_min x | s.e. | mean abs(w_perp), k_min y | s.e. |",
             "|---|---|---|---|---|"]
    for j in range(0, len(tau), max(1, int(round(10 / sec["sample_every"])))):
        lines.append(f"| {tau[j]:.1f} | {mean[j, 0]:.4f} | {se[j, 0]:.4f} | {mean[j, 1]:.4f} | {se[j, 1]:.4f} |")
    write_text_atomic(outdir / "md_ensemble.md", "\n".join(lines) + "\n")
    fig = Figure(figsize=(7, 4))
    ax = fig.add_subplot(1, 1, 1)
    for c, label in enumerate(("k along x", "k along y")):
        ax.plot(tau, mean[:, c], color=f"C{c}", label=label)
        ax.fill_between(tau, mean[:, c] - se[:, c], mean[:, c] + se[:, c], color=f"C{c}", alpha=0.3, lw=0)
    ax.set_xlabel(r"$\tau$ (collisions per particle)")
    ax.set_ylabel(r"$|w_\perp(k_{min})|$, mean $\pm$ s.e. over seeds")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(outdir / "md_ensemble.png", dpi=130)
