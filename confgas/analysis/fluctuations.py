"""Fluctuations of the homogeneous state: MD ensembles against fluctuating hydrodynamics
(docs/fluctuations.md#md-against-fluctuating-hydrodynamics).

Per restitution coefficient alpha the homogeneous steady state of ``N`` disks at ``density`` (alpha < 1:
Delta = Delta*_st v0, the first-Sonine steady state; alpha = 1: equilibrium, Delta = 0) is sampled by

* ``seeds`` MD runs: random disks at T = 1, ``tau_equil`` collisions per particle to reach the state,
  then ``tau_run`` more, sampled every ``sample_every``;
* ``fh.seeds`` runs of fluctuating hydrodynamics (``fh.scheme``: spectral, :mod:`confgas.pde.fluctuating`, or
  the weno scheme's face noise, :mod:`confgas.pde.weno_noise`) on the same box
  (side ``sqrt(N n*)`` l) and grid ``fh.grid``, from the uniform state, the first ``fh.s_equil``
  discarded, then as long as the MD (in s) and sampled as often;

at every wavevector ``k = 2 pi (m_x, m_y)/L`` with ``0 <= m_x, |m_y| <= harmonics`` (a half plane,
k != 0), in the mode convention of :mod:`.modes` (``A = 2 <f e^{-ik.l}>``, fields rho, w_par, w_perp,
theta).  Results:

* static structure factors ``S_f(k) = N <|A_f(k)|^2>/4`` (ideal-gas equilibrium: 1, 1/2, 1/2, 1;
  hard disks: ``S_rho(k -> 0)`` = :func:`~confgas.theory.enskog.structure_factor_zero`);
* the normalised time correlations ``C_f(t) = Re<A_f(t) A_f(0)*>/<|A_f|^2>`` at the smallest |k|
  (the x and y wavevectors together), against the linearised theory: ``C_f(t) = Re G_ff(t)`` with
  G the propagator of (2.18)–(2.20) (:func:`confgas.theory.linear_modes` from a unit amplitude), dilute and
  Enskog at the MD's density;
* the rates of the sound, heat and shear modes fitted to the MD's and the FH's correlations,
  beside the theories' eigenvalues, per shell of equal |k| (:func:`shell_rates`): the dispersion of sound
  and the k dependence of the damping;
* the noise amplitude the MD needs, per k: ``S_md/S_fh`` of w_perp (the stress factor: the
  transverse mode is linear in it) and of theta (an effective heat-noise factor).

Errors are standard errors over seeds (each seed's mean is one independent sample).  The MD is
mapped to s by its collision clock in the steady state, ``s = tau/(chi(n) sqrt(2 pi)(1 - a2/16))``
with the measured a2 and the Enskog factor chi (docs/md.md#enskog-factor).

Scene table ``[fluctuations]`` (defaults :data:`DEFAULTS`); output: ``fluctuations/md/<alpha>_seed<i>/``
and ``fluctuations/fh/<alpha>_seed<i>/`` (one task each, :mod:`.executor`), ``fluctuations.h5``
(layout :func:`write_summary`), ``fluctuations.md`` and ``fluctuations.png``.
"""

import json
import math
from pathlib import Path

import h5py
import numpy as np
from matplotlib.figure import Figure
from tqdm import tqdm

from ..io import atomic_h5, write_parameters, write_text_atomic
from ..locks import locks_folder
from ..params import check_hydrodynamic_box, check_int, check_positive, check_range, with_defaults
from ..theory import TransportTable, linear_modes, mode_rates
from ..theory import closed_forms as cf
from ..theory.enskog import density_factors, structure_factor_zero
from .correlations import RATES, correlation, jackknife_rates
from .executor import Task, run_tasks
from .modes import FIELDS, particle_modes
from .pde_data import read_modes

DEFAULTS = dict(alphas=[1.0], N=2000, density=0.05, seeds=8, tau_equil=100.0, tau_run=2000.0, sample_every=1.0,
                harmonics=3, lag_max=20.0, executor="local", scheduler=None, workers=None,
                fh=dict(grid=[12, 12], scheme="spectral", dt=0.1, seeds=4, s_equil=40.0, stress=1.0, heat=1.0,
                        cooling=0.0, k_max=None))
FH_KEYS = set(DEFAULTS["fh"])
S_IDEAL = np.array([1.0, 0.5, 0.5, 1.0])     # ideal-gas equilibrium per particle (docs/fluctuations.md#covariances)


def check(sec) -> dict:
    """Validated ``[fluctuations]`` with defaults filled in (ValueError naming the key)."""
    with_defaults("fluctuations", sec, DEFAULTS)   # the unknown keys; fh is merged below
    fh = {**DEFAULTS["fh"], **sec.get("fh", {})}
    if set(fh) - FH_KEYS:
        raise ValueError(f"fluctuations.fh: unknown keys {sorted(set(fh) - FH_KEYS)}; allowed {sorted(FH_KEYS)}")
    sec = {**DEFAULTS, **sec, "fh": fh}
    for a in sec["alphas"]:
        check_range("fluctuations.alphas", a, 0.0, 1.0, lo_open=True)
    check_int("fluctuations.N", sec["N"], 16)
    check_range("fluctuations.density", sec["density"], 0.0, 0.5, lo_open=True)
    check_hydrodynamic_box("fluctuations", sec["N"], sec["density"])
    check_int("fluctuations.seeds", sec["seeds"], 2)
    check_int("fluctuations.harmonics", sec["harmonics"], 1)
    for key in ("tau_equil", "tau_run", "sample_every", "lag_max"):
        check_positive(f"fluctuations.{key}", sec[key])
    if sec["tau_run"] < 4 * sec["sample_every"]:
        raise ValueError(f"fluctuations.tau_run = {sec['tau_run']} must hold at least 4 samples "
                         f"(sample_every = {sec['sample_every']})")
    check_int("fluctuations.fh.seeds", fh["seeds"], 2)
    for key in ("dt", "s_equil"):
        check_positive(f"fluctuations.fh.{key}", fh[key])
    if len(fh["grid"]) != 2:
        raise ValueError(f"fluctuations.fh.grid = {fh['grid']!r} must be [nx, ny]")
    _fh_solver(fh)                                          # a scheme with stochastic fluxes, now
    box = box_length(sec)
    grid = _grid(box, fh["grid"])
    noise(sec["density"], fh).check_grid(grid, _noise_band(grid, fh))   # refuses too few particles per cell, now
    k_top = 2 * math.pi * sec["harmonics"] / box
    band = 2 * math.pi / box * (min(fh["grid"]) / 3)        # the 2/3-dealiased band: |m| < n/3
    if sec["harmonics"] >= min(fh["grid"]) / 3:
        raise ValueError(f"fluctuations.harmonics = {sec['harmonics']} (k up to {k_top:.3g}/l) lies outside the "
                         f"band of fh.grid {fh['grid']} (|k| < {band:.3g}/l): use a finer grid or fewer harmonics")
    return sec


def box_length(sec) -> float:
    """Side of the box in units l = 1/(n sigma): sqrt(N n*)."""
    return math.sqrt(sec["N"] * sec["density"])


def wavevectors(sec) -> np.ndarray:
    """(K, 2) wavevectors in 1/l: 2 pi (m_x, m_y)/L, 0 <= m_x, |m_y| <= harmonics, half plane, k != 0,
    sorted by |k| (the first two are the smallest |k| along x and y)."""
    h = sec["harmonics"]
    ms = [(mx, my) for mx in range(h + 1) for my in range(-h, h + 1) if mx > 0 or my > 0]
    ms.sort(key=lambda m: (m[0] ** 2 + m[1] ** 2, m[1] != 0, m))
    return 2 * math.pi / box_length(sec) * np.array(ms, dtype=float)


EQUILIBRIUM_DELTA_STAR = 1e-12   # the PDE's and the linear theory's Delta*_H(0) at alpha = 1 (they need > 0;
                                 # zeta* ~ 1e-12 keeps the reference at rest)


def steady(alpha) -> tuple[float, float]:
    """(Delta*_st, a2) of the first-Sonine steady state; (0, 0) at alpha = 1 (equilibrium)."""
    if alpha == 1.0:
        return 0.0, 0.0
    from ..theory import steady_state

    st = steady_state(alpha)
    return float(st.delta_star), float(st.a2)


def reference_delta_star(alpha) -> float:
    """Delta*_H(0) of the FH runs and the linear theory: Delta*_st, or :data:`EQUILIBRIUM_DELTA_STAR`."""
    return steady(alpha)[0] or EQUILIBRIUM_DELTA_STAR


def noise(density, fh, seed=0):
    """The :class:`~confgas.pde.noise.Noise` of the FH runs (amplitudes from the ``fh`` table)."""
    from ..pde.noise import Noise

    return Noise(density, stress=fh["stress"], heat=fh["heat"], cooling=fh["cooling"], seed=seed, k_max=fh["k_max"])


def _fh_solver(fh):
    """The stochastic solver of the ``fh`` table's scheme (ValueError naming ``fluctuations.fh.scheme``)."""
    from ..pde import solvers

    try:
        return solvers.get(solvers.solver_for(fh["scheme"], None, True))
    except ValueError as err:
        raise ValueError(f"fluctuations.fh.scheme = {fh['scheme']!r}: {err}") from None


def _noise_band(grid, fh):
    """The noisy modes on ``grid`` of the ``fh`` table's scheme (:meth:`Noise.band` among the modes the scheme
    evolves, :meth:`Discretisation.mode_mask <confgas.pde.schemes.Discretisation.mode_mask>`)."""
    from ..pde import schemes
    from ..pde.spectral import symbols

    mask = schemes.get(fh["scheme"]).mode_mask(grid)
    return noise(0.5, fh).band(mask, symbols(grid)[2].real)   # the band: density aside


def _grid(box, shape):
    from ..pde import make_grid

    return make_grid([box, box], shape)


# --- the runs (tasks) -----------------------------------------------------------------------------

@locks_folder("outdir")
def md_run(outdir, *, alpha, N, density, seed, tau_equil, tau_run, sample_every, ks):
    """One MD run of the module docstring: ``outdir/fluct_md.h5`` with ``tau`` (n,), ``amplitudes``
    (n, K, 4) complex, ``temperature``, ``a2`` (n,), attrs alpha, N, density, seed, delta."""
    from ..md import EDMD  # the MD kernels are compiled only when a scene needs them
    from ..md.observables import sample

    delta = steady(alpha)[0] * math.sqrt(2.0)
    sim = EDMD.random(N, density, T0=1.0, seed=seed, alpha=alpha, delta=delta)
    per_tau = N / 2
    sim.run(int(round(tau_equil * per_tau)))
    n = int(tau_run / sample_every)
    step = max(1, int(round(sample_every * per_tau)))
    length = 1 / density
    amps, tau, temp, a2 = np.empty((n, len(ks), 4), complex), np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        sim.run(step)
        pos, vel = sim.state()
        amps[i] = particle_modes(pos, vel, sim.box, ks, length)
        obs = sample(pos, vel, sim.box)
        tau[i], temp[i], a2[i] = sim.tau, obs["temperature"], obs["a2"]
    path = Path(outdir) / "fluct_md.h5"
    with atomic_h5(path) as h5:
        h5.attrs.update(alpha=alpha, N=N, density=density, seed=seed, delta=delta)
        h5["tau"], h5["amplitudes"], h5["temperature"], h5["a2"], h5["k"] = tau, amps, temp, a2, ks
    return path


STOP_MARGIN = 1.0   # s of samples dropped before an FH run's stop (the excursion that ended it builds up)


def fh_run(outdir, *, alpha, N, density, seed, fh, s_run, s_sample, ks):
    """One FH run (table ``fh``) from the uniform state to ``fh["s_equil"] + s_run``, sampled every
    ``s_sample`` at ``ks`` (``outdir/pde.h5``, :func:`confgas.pde.run.run`), reduced to
    ``outdir/fh.h5``: ``s`` (n,) and canonical ``amplitudes`` (n, K, 4) after ``s_equil``, attrs
    ``status`` ("complete", or "stopped" when a cell went unphysical: Gaussian noise has tails, the
    samples up to :data:`STOP_MARGIN` before the stop are kept), ``error``, ``s_stop``."""
    from ..errors import UnphysicalStateError
    from ..pde import ConfinedGasPDE, initial
    from ..pde.run import run

    g = _grid(math.sqrt(N * density), fh["grid"])
    d0 = reference_delta_star(alpha)
    pde = ConfinedGasPDE(alpha, d0, scheme=fh["scheme"], fluctuations=noise(density, fh, seed))
    state = initial.from_primitives(g, *np.zeros((4, *g.shape)))
    path, status, error, s_stop = Path(outdir) / "pde.h5", "complete", "", math.nan
    solver = _fh_solver(fh)
    try:
        run(pde, state, fh["s_equil"] + s_run, path, solver=solver.name, adaptive=not solver.fixed_steps,
            dt=fh["dt"], track=[tuple(k) for k in ks], sample_interval=s_sample, progress=False)
    except UnphysicalStateError as err:
        path, status, error, s_stop = path.with_name(path.name + ".part"), "stopped", str(err), err.time
    s_axis, amps = read_modes(path)
    keep = (s_axis >= fh["s_equil"] - 1e-9) & ~(s_axis > s_stop - STOP_MARGIN)
    out = Path(outdir) / "fh.h5"
    with atomic_h5(out) as h5:
        h5.attrs.update(status=status, error=error, s_stop=s_stop, alpha=alpha, seed=seed)
        h5["s"], h5["amplitudes"] = s_axis[keep], amps[keep]
    return out


def s_per_tau(density, a2) -> float:
    """s per collision per particle in the steady state (module docstring)."""
    return 1.0 / (density_factors(density).chi * cf.collision_rate(a2))


def run_scene(scene, outdir) -> Path:
    """Run (or resume) every missing MD and FH task, then write the summary; return its path."""
    sec = check(scene.get("fluctuations", {}))
    outdir = Path(outdir) / "fluctuations"
    ks = wavevectors(sec)
    fh = sec["fh"]
    # the FH runs as long as the MD, in s, with the MD's sample interval; a2 of the first-Sonine steady state
    results = {}
    for alpha in tqdm(sec["alphas"], desc="fluctuations", unit="alpha"):
        sps = s_per_tau(sec["density"], steady(alpha)[1])
        md_tasks = [Task(f"md{alpha:g}_seed{i}", md_run, outdir / "md" / f"{alpha:g}_seed{i}",
                         dict(alpha=alpha, N=sec["N"], density=sec["density"], seed=i, tau_equil=sec["tau_equil"],
                              tau_run=sec["tau_run"], sample_every=sec["sample_every"], ks=ks),
                         expect="fluct_md.h5") for i in range(sec["seeds"])]
        fh_tasks = [Task(f"fh{alpha:g}_seed{i}", fh_run, outdir / "fh" / f"{alpha:g}_seed{i}",
                         dict(alpha=alpha, N=sec["N"], density=sec["density"], seed=i, fh=fh,
                              s_run=sec["tau_run"] * sps, s_sample=sec["sample_every"] * sps, ks=ks),
                         expect="fh.h5") for i in range(fh["seeds"])]
        outcomes = run_tasks(md_tasks + fh_tasks, executor=sec["executor"], scheduler=sec["scheduler"],
                             workers=sec["workers"], report=outdir / f"tasks_{alpha:g}.json")
        failed = [o for o in outcomes if o.status not in ("ok", "skipped")]
        if failed:   # a run that went unphysical is not a failed task (fh_run keeps its samples)
            raise RuntimeError(f"fluctuations: {len(failed)} task(s) failed, first {failed[0].key}: {failed[0].error}")
        md = [o.path for o in outcomes if o.key.startswith("md")]
        fhp = [o.path for o in outcomes if o.key.startswith("fh")]
        results[alpha] = reduce(sec, alpha, md, fhp, ks)
    return write_summary(Path(outdir).parent, sec, ks, results)


# --- reduction ------------------------------------------------------------------------------------

def _mean_err(per_seed):
    per_seed = np.asarray(per_seed)
    return per_seed.mean(axis=0), per_seed.std(axis=0, ddof=1) / math.sqrt(len(per_seed))


def reduce(sec, alpha, md_paths, fh_paths, ks) -> dict:
    """Structure factors, correlations, the linear theory, the mode rates and the fitted amplitudes of one
    alpha."""
    N = sec["N"]
    s_md, md_amps, a2s, temps = [], [], [], []
    for p in md_paths:
        with h5py.File(p, "r") as h5:
            amps = h5["amplitudes"][()]
            a2s.append(float(np.mean(h5["a2"][()])))
            temps.append(float(np.mean(h5["temperature"][()])))
        s_md.append(N * np.mean(np.abs(amps) ** 2, axis=0) / 4)
        md_amps.append(amps)
    sps = s_per_tau(sec["density"], float(np.mean(a2s)))
    ds = sec["sample_every"] * sps
    lags = np.arange(int(sec["lag_max"] / ds) + 1)
    c_md = [np.stack([correlation(a[:, :2, f], lags) for f in range(4)], axis=-1) for a in md_amps]
    s_fh, c_fh, fh_amps, stops, ds_fh = [], [], [], [], ds
    for p in fh_paths:
        with h5py.File(p, "r") as h5:
            s_axis, amps = h5["s"][()], h5["amplitudes"][()]
            if h5.attrs["status"] != "complete":
                stops.append(float(h5.attrs["s_stop"]))
        if len(s_axis) <= 4 * len(lags):        # stopped too early to contribute
            continue
        ds_fh = float(s_axis[1] - s_axis[0])    # the first-Sonine a2's clock: within 0.1 % of the MD's
        s_fh.append(N * np.mean(np.abs(amps) ** 2, axis=0) / 4)
        c_fh.append(np.stack([correlation(amps[:, :2, f], lags) for f in range(4)], axis=-1))
        fh_amps.append(amps)
    (smd, smd_e), (cmd, cmd_e) = _mean_err(s_md), _mean_err(c_md)
    if len(s_fh) < 2:   # every FH run (but one) stopped before it had a correlation time of samples
        (sfh, sfh_e), (cfh, cfh_e) = ((np.full_like(a, np.nan), np.full_like(a, np.nan)) for a in (smd, cmd))
    else:
        (sfh, sfh_e), (cfh, cfh_e) = _mean_err(s_fh), _mean_err(c_fh)
    k_min = float(np.hypot(*ks[0]))
    dilute, dense = TransportTable(alpha), TransportTable(alpha, density=sec["density"])
    theory = linear_correlations(alpha, k_min, lags * ds, dilute)
    theory_enskog = linear_correlations(alpha, k_min, lags * ds, dense)
    shells, rates, rates_err = shell_rates(alpha, ks, (ds, md_amps), (ds_fh, fh_amps), sec["lag_max"], dilute, dense)
    ratio = smd / sfh
    ratio_e = ratio * np.hypot(smd_e / smd, sfh_e / sfh)
    return dict(s_md=smd, s_md_err=smd_e, s_fh=sfh, s_fh_err=sfh_e, lag_s=lags * ds, lag_s_fh=lags * ds_fh,
                c_md=cmd, c_md_err=cmd_e, c_fh=cfh, c_fh_err=cfh_e, c_theory=theory, c_theory_enskog=theory_enskog,
                k_shells=shells, rates=rates, rates_err=rates_err, ratio=ratio, ratio_err=ratio_e,
                a2_md=float(np.mean(a2s)), temperature_md=float(np.mean(temps)), fh_runs=float(len(s_fh)),
                fh_stops=np.array(stops, dtype=float))


def linear_correlations(alpha, k, lag_s, table) -> np.ndarray:
    """(L, 4) Re G_ff(t) of (2.18)–(2.20) with ``table`` in the steady state at |k| = ``k``: each field's
    amplitude after ``lag_s`` from a unit amplitude of itself (the equal-time cross-covariances vanish at
    equilibrium, so this is the normalised autocorrelation there)."""
    d0 = reference_delta_star(alpha)
    out = np.empty((len(lag_s), 4))
    for f, name in enumerate(FIELDS):
        out[:, f] = np.real(linear_modes(alpha, d0, k, np.asarray(lag_s, float), table=table,
                                         **{name: 1.0}).amplitudes()[:, f])
    return out


RATE_SOURCES = ("md", "fh", "dilute", "enskog")   # the rows of shell_rates
LAG_DECAYS = 4.0   # a shell's correlations are fitted over 4 decay times of its slowest mode (or lag_max)


def shell_rates(alpha, ks, md, fh, lag_max, dilute, dense) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per shell of equal |k| among ``ks``: ``(|k| (S,), rates (S, 4, 4), errors (S, 4, 4))``, rates per unit s
    in rows :data:`RATE_SOURCES` and columns :data:`~.correlations.RATES`: the MD's and the FH's fitted to
    their seeds' correlations over the shell's wavevectors (``md``, ``fh``: ``(ds, [(n, K, 4) amplitudes per
    seed])``; jackknife errors), the dilute (``dilute`` table) and the Enskog (``dense``) theory's exact
    eigenvalues (errors 0)."""
    kmag = np.hypot(ks[:, 0], ks[:, 1])
    shells = np.unique(np.round(kmag, 12))
    rates, errors = np.full((len(shells), 4, len(RATES)), np.nan), np.zeros((len(shells), 4, len(RATES)))
    d0 = reference_delta_star(alpha)
    for i, k in enumerate(shells):
        theory = [mode_rates(alpha, d0, k, table=t) for t in (dilute, dense)]
        for row, r in enumerate(theory):
            rates[i, 2 + row] = r.frequency, r.sound_damping, r.heat_damping, -r.shear
        slowest = np.nanmin(rates[i, 2, 1:])
        idx = np.flatnonzero(np.isclose(kmag, k))
        for row, ((ds, amps), guess) in enumerate(zip((md, fh), theory[::-1])):   # MD from Enskog, FH from dilute
            if len(amps) < 2:
                errors[i, row] = np.nan
                continue
            lags = np.arange(int(min(lag_max, LAG_DECAYS / slowest) / ds) + 1)
            c = np.array([[correlation(a[:, idx, f], lags) for f in (0, 2)] for a in amps])
            rates[i, row], errors[i, row] = jackknife_rates(lags * ds, c[:, 0], c[:, 1], guess)
    return shells, rates, errors


def write_summary(outdir, sec, ks, results) -> Path:
    """``fluctuations.h5``: ``parameters/`` (the table), ``k`` (K, 2) in 1/l, attr ``fields``; per alpha a
    group ``alpha<a>`` with ``s_md``, ``s_md_err``, ``s_fh``, ``s_fh_err``, ``ratio``, ``ratio_err`` (K, 4),
    ``lag_s``, ``lag_s_fh`` (L,: the MD's and the FH's lags in s), ``c_md``, ``c_md_err``, ``c_fh``,
    ``c_fh_err``, ``c_theory`` (L, 4; the dilute theory), ``c_theory_enskog`` (L, 4; the Enskog theory at the
    MD's density), ``k_shells`` (S,), ``rates``, ``rates_err`` (S, 4, 4: per shell of
    equal |k|, rows attr ``rate_sources``, columns attr ``rates``; :func:`shell_rates`), ``fh_stops`` (s at
    which FH runs stopped on an unphysical cell),
    attrs ``a2_md``, ``temperature_md``, ``fh_runs`` (those used), ``s0_hard_disks``; and
    ``fluctuations.md``, ``fluctuations.png``."""

    path = Path(outdir) / "fluctuations.h5"
    s0 = structure_factor_zero(sec["density"])
    with atomic_h5(path) as h5:
        write_parameters(h5, {"fluctuations": json.dumps(sec)})
        h5["k"] = ks
        h5.attrs["fields"] = ",".join(FIELDS)
        h5.attrs["rate_sources"], h5.attrs["rates"] = ",".join(RATE_SOURCES), ",".join(RATES)
        for alpha, res in results.items():
            g = h5.create_group(f"alpha{alpha:g}")
            for key, value in res.items():
                if isinstance(value, float):
                    g.attrs[key] = value
                else:
                    g[key] = value
            g.attrs["s0_hard_disks"] = s0
    write_text_atomic(Path(outdir) / "fluctuations.md", table_text(sec, ks, results, s0))
    plot(results, ks, s0, Path(outdir) / "fluctuations.png")
    return path


def table_text(sec, ks, results, s0) -> str:
    kmag = np.hypot(ks[:, 0], ks[:, 1])
    lines = [f"# Fluctuations: N = {sec['N']}, n = {sec['density']}, MD {sec['seeds']} seeds x tau {sec['tau_run']:g}, "
             f"FH {sec['fh']['seeds']} seeds on {sec['fh']['grid']}",
             "", f"Ideal gas S = 1, 1/2, 1/2, 1; hard disks S_rho(0) = {s0:.4f}.", ""]
    for alpha, r in results.items():
        stops = ", ".join(f"{x:.0f}" for x in r["fh_stops"]) or "none"
        lines += [f"## alpha = {alpha:g} (MD a2 = {r['a2_md']:.4f}, T = {r['temperature_md']:.4f}; "
                  f"{r['fh_runs']:.0f} FH runs used, stopped on an unphysical cell at s = {stops})", "",
                  "| |k| l | " + " | ".join(f"S_{f} MD | S_{f} FH" for f in FIELDS) + " | w_perp MD/FH | theta MD/FH |",
                  "|---|" + "---|" * 10]
        for i, k in enumerate(kmag):
            cells = [f"{r['s_md'][i, f]:.3f}±{r['s_md_err'][i, f]:.3f} | "
                     f"{r['s_fh'][i, f]:.3f}±{r['s_fh_err'][i, f]:.3f}" for f in range(4)]
            lines.append(f"| {k:.3f} | " + " | ".join(cells)
                         + f" | {r['ratio'][i, 2]:.3f}±{r['ratio_err'][i, 2]:.3f}"
                         + f" | {r['ratio'][i, 3]:.3f}±{r['ratio_err'][i, 3]:.3f} |")
        lines += ["", "Mode rates per unit s (fits of C_rho and C_w_perp over each shell's wavevectors, jackknife "
                  "errors over seeds; theories: the generator's eigenvalues):", "",
                  "| |k| l | | " + " | ".join(RATES) + " |", "|---|---|" + "---|" * len(RATES)]
        for k, rows, errs in zip(r["k_shells"], r["rates"], r["rates_err"]):
            for source, v, e in zip(RATE_SOURCES, rows, errs):
                lines.append(f"| {k:.3f} | {source} | " + " | ".join(
                    f"{x:.4f}" + (f"±{y:.4f}" if y > 0 else "") for x, y in zip(v, e)) + " |")
        lines.append("")
    return "\n".join(lines) + "\n"


def plot(results, ks, s0, path):
    kmag = np.hypot(ks[:, 0], ks[:, 1])
    fig = Figure(figsize=(13, 3.2 * len(results) * 3))
    axes = fig.subplots(3 * len(results), 4, squeeze=False)
    for row, (alpha, r) in enumerate(results.items()):
        plot_rates(axes[3 * row + 2], alpha, r)
        for f, name in enumerate(FIELDS):
            ax = axes[3 * row, f]
            ax.errorbar(kmag, r["s_md"][:, f], r["s_md_err"][:, f], fmt="o", ms=3, label="MD")
            ax.errorbar(kmag * 1.01, r["s_fh"][:, f], r["s_fh_err"][:, f], fmt="s", ms=3, label="FH")
            ax.axhline(S_IDEAL[f], color="k", lw=0.8, label="ideal gas")
            if name == "rho":
                ax.axhline(s0, color="k", ls="--", lw=0.8, label="hard disks S(0)")
            ax.set(title=f"alpha = {alpha:g}: S_{name}(k)", xlabel="|k| l")
            ax = axes[3 * row + 1, f]
            ax.errorbar(r["lag_s"], r["c_md"][:, f], r["c_md_err"][:, f], fmt="o", ms=2, label="MD")
            ax.errorbar(r["lag_s_fh"], r["c_fh"][:, f], r["c_fh_err"][:, f], fmt="s", ms=2, label="FH")
            ax.plot(r["lag_s"], r["c_theory"][:, f], "k-", lw=1, label="linear theory")
            ax.plot(r["lag_s"], r["c_theory_enskog"][:, f], "k--", lw=1, label="Enskog theory")
            ax.set(title=f"C_{name}(s) at |k| l = {kmag[0]:.3f}", xlabel="lag s")
    axes[0, 0].legend(fontsize=7)
    axes[1, 0].legend(fontsize=7)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


def plot_rates(axes, alpha, r):
    """The dispersion of sound (omega/k) and the damping rates over k^2 against |k|, one panel each."""
    k = r["k_shells"]
    scale = (k, k ** 2, k ** 2, k ** 2)
    titles = ("omega/k (sound speed)", "Gamma_sound/k^2", "Gamma_heat/k^2", "Gamma_shear/k^2 (eta*)")
    for q, ax in enumerate(axes):
        for row, (source, style) in enumerate(zip(RATE_SOURCES, ("o", "s", "k-", "k--"))):
            y, e = r["rates"][:, row, q] / scale[q], r["rates_err"][:, row, q] / scale[q]
            if source in ("md", "fh"):
                ok = e < np.abs(y)   # a fit whose error exceeds its value says nothing: not drawn
                ax.errorbar(k[ok] * (1 + 0.01 * row), y[ok], e[ok], fmt=style, ms=3, label=source.upper())
            else:
                ax.plot(k, y, style, lw=1, label=f"{source} theory")
        ax.set(title=f"alpha = {alpha:g}: {titles[q]}", xlabel="|k| l")
    axes[0].legend(fontsize=7)
