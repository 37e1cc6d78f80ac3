"""The analysis components a scene may name, each registered once with :func:`component`.

A component declares its table (a key spec, :mod:`confgas.analysis.schema`), the keys of other
tables it needs, a check of its table against the whole scene, and its runner.  A component that
``writes`` its own file (``md.h5``, ``pde.h5``, ...) gets that file linked into ``run.h5``; the
others write into ``run.h5`` directly.  Tables and runners of the MD and PDE components live in
their modules, imported only when a scene names them (``keys`` is a function for that reason),
so components a scene does not name are neither imported nor compiled.
"""

import importlib
import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Annotated, Literal

import h5py
from annotated_types import Ge, Gt, Interval

from ..io import atomic_h5, write_parameters, write_text_atomic
from ..locks import locks_folder
from ..theory import D_FAR
from . import imposed, spontaneous, theory_runs
from .executor import EXECUTORS
from .modes import FIELDS
from .pde_data import OPTIONS, PDE_MODELS, pde_options
from .schema import table

POSITIVE = Annotated[float, Gt(0)]
COUNT = Annotated[int, Ge(2)]
TITLE = (str, "", "figure title (empty: one made of the parameters)")


@dataclass(frozen=True)
class Component:
    """One analysis component (see the module docstring)."""

    name: str
    doc: str
    keys: Callable[[], dict]        # its table's key spec
    run: Callable                   # run(scene, outdir, h5) -> figures, or with ``writes``: run(scene, outdir) -> file
    needs: tuple = ()               # dotted keys of other tables it needs ("initial.k")
    check: Callable | None = None   # check(scene): ValueError if the table does not fit the scene
    writes: str | None = None       # the file it writes (linked into run.h5), if any
    heavy: bool = False             # needs the MD or PDE kernels

    @property
    def model(self):
        """The pydantic model of its table (made on first use)."""
        return _model(self.name)


REGISTRY: dict[str, Component] = {}


def component(name, *, doc, keys, needs=(), check=None, writes=None, heavy=False):
    """Register the decorated runner as the component ``name`` (fields: :class:`Component`)."""
    def register(run):
        if name in REGISTRY:
            raise ValueError(f"component {name!r} is registered twice")
        REGISTRY[name] = Component(name, doc, keys, run, tuple(needs), check, writes, heavy)
        return run
    return register


def _module_component(name, *, doc, keys, writes, heavy=False):
    """Register the component ``name`` whose check and runner are ``check(table)`` and
    ``run_scene(scene, outdir)`` of the module ``confgas.analysis.<name>``, imported on first use."""
    def load():
        return importlib.import_module(f".{name}", __package__)

    def check(scene):
        load().check(scene[name])

    def run(scene, outdir):
        return load().run_scene(scene, outdir)

    component(name, doc=doc, keys=keys, check=check, writes=writes, heavy=heavy)(run)


@cache
def _model(name):
    return table(name, REGISTRY[name].keys())


def _with_defaults(defaults: dict, **typed) -> dict:
    """Key spec from ``typed`` ({key: (type, meaning)}) and the module's ``defaults``."""
    if set(typed) != set(defaults):
        raise TypeError(f"the table and the module's defaults differ in {sorted(set(typed) ^ set(defaults))}")
    return {key: (kind, defaults[key], meaning) for key, (kind, meaning) in typed.items()}


def _comparison_pde(defaults: dict) -> dict:
    """The ``pde = {...}`` sub-table of a comparison: the PDE's own keys, the comparison's defaults."""
    from ..pde.run import SCENE_KEYS  # comparisons run the PDE anyway

    return {key: (SCENE_KEYS[key][0], defaults.get(key), SCENE_KEYS[key][2]) for key in sorted(OPTIONS)}


def _below_d_far(scene, name):
    """A PDE's reference state needs Delta*(0) < d_far strictly (docs/theory.md#normal-solutions)."""
    d0 = scene["initial"]["delta_star0"]
    if not d0 < D_FAR:
        raise ValueError(f"initial.delta_star0 = {d0!r} must be below d_far = {D_FAR:g} for the PDE of [{name}]")


# --- theory ------------------------------------------------------------------------------------

def _check_coefficients(scene):
    sec = scene["coefficients"]
    if not sec["delta_max"] > sec["delta_min"]:
        raise ValueError(f"coefficients.delta_max = {sec['delta_max']!r} must exceed delta_min = {sec['delta_min']!r}")


@component("coefficients", doc="Normal-solution coefficients against Delta* (Figs. 1-2).", needs=("model.alpha",),
           check=_check_coefficients, keys=lambda: dict(
               delta_min=(POSITIVE, 1e-4, "smallest Delta*"),
               delta_max=(Annotated[float, Interval(gt=0, le=D_FAR)], 0.5, "largest Delta* (up to d_far)"),
               points=(COUNT, 500, "points of the Delta* grid"),
               fields=(list[Literal[theory_runs.COEFF_NAMES]], ["a2"], "coefficients to plot (all are stored)"),
               title=TITLE))
def _coefficients(scene, outdir, h5):
    return theory_runs.run_coefficients(scene["coefficients"], scene["model"]["alpha"], h5, outdir, scene["name"],
                                        scene["model"]["density"])


@component("homogeneous", doc="Homogeneous evolution T_H(s), Delta*_H(s), tau(s).",
           needs=("model.alpha", "initial.delta_star0"), keys=lambda: dict(
               s_max=(POSITIVE, 100.0, "final time s"), samples=(COUNT, 501, "samples in [0, s_max]"), title=TITLE))
def _homogeneous(scene, outdir, h5):
    return theory_runs.run_homogeneous(scene["homogeneous"], scene["model"]["alpha"], scene["initial"], h5, outdir,
                                       scene["name"], scene["model"]["density"])


@component("linear", doc="Linear modes (2.18)-(2.20) from the `[initial]` mode (Figs. 3-4).",
           needs=("model.alpha", "initial.delta_star0", "initial.k"), keys=lambda: dict(
               s_max=(POSITIVE, 400.0, "final time s"), samples=(COUNT, 801, "samples in [0, s_max]"),
               rtol=(POSITIVE, 1e-10, "relative tolerance of the mode ODE"), title=TITLE))
def _linear(scene, outdir, h5):
    return theory_runs.run_linear(scene["linear"], scene["model"]["alpha"], scene["initial"], h5, outdir,
                                  scene["name"], scene["model"]["density"])


# --- comparisons -------------------------------------------------------------------------------

def _check_imposed(scene):
    from ..md.scene import md_section  # the ensemble's MD scene, checked by the MD itself

    sec = scene["imposed"]
    imposed.check(sec)
    pde_options(sec["pde"], "imposed")
    _below_d_far(scene, "imposed")
    md_section(imposed.md_scene(sec, scene["model"]["alpha"], scene["initial"]["delta_star0"], 0))


@component("imposed", doc="MD ensemble vs nonlinear PDE vs linear theory from one imposed mode "
                          "(confgas.analysis.imposed).", needs=("model.alpha", "initial.delta_star0"),
           check=_check_imposed, heavy=True, keys=lambda: _with_defaults(
               imposed.DEFAULTS,
               N=(Annotated[int, Ge(2)], "disks per MD run"), density=(POSITIVE, "number density of the MD"),
               field=(Literal[FIELDS], "the imposed mode, amplitude * cos(k.r)"),
               amplitude=(float, "velocity in units v0(0); rho, theta relative; |.| < 1"),
               direction=(Literal["x", "y"], "k along x or y; k = 2 pi l/L = k_min, where the MD records its modes"),
               seeds=(Annotated[int, Ge(1)], "MD ensemble size (seeds 0 .. seeds-1)"),
               antithetic=(bool, "each seed runs with +amplitude and -amplitude from the same thermal state; the "
                                 "member is (run+ - run-)/2"),
               time_axis=(Literal["collisions", "temperature"],
                          "map MD samples to s by collision count or by the measured T(tau)/T(0)"),
               tau_max=(POSITIVE, "MD run length, collisions per particle"),
               sample_every=(POSITIVE, "tau between MD samples"),
               executor=(Literal[EXECUTORS], "where the ensemble runs"),
               scheduler=(str, "address of a running Dask scheduler (executor dask)"),
               workers=(Annotated[int, Ge(1)], "worker processes (default: one per core)"),
               pde_models=(list[Literal[tuple(PDE_MODELS)]],
                           "transport models of the PDE: dilute (curve pde), enskog at the MD's density "
                           "(pde_enskog), dense (pde_dense: enskog with a closure diverging at random close packing)"),
               pde=(_comparison_pde(imposed.DEFAULTS["pde"]), "the PDE's options")))
def _imposed(scene, outdir, h5):
    return imposed.run_imposed(scene["imposed"], scene["model"]["alpha"], scene["initial"]["delta_star0"], h5,
                               outdir, scene["name"])


def _check_spontaneous(scene):
    spontaneous.check(scene["spontaneous"])
    pde_options(scene["spontaneous"]["pde"], "spontaneous")
    _below_d_far(scene, "spontaneous")


@component("spontaneous", doc="One MD trajectory; PDE and linear theory started from its coarse-grained fields "
                              "(confgas.analysis.spontaneous).", needs=("model.alpha", "initial.delta_star0"),
           check=_check_spontaneous, heavy=True, keys=lambda: _with_defaults(
               spontaneous.DEFAULTS,
               N=(Annotated[int, Ge(2)], "disks"), density=(POSITIVE, "number density"),
               seed=(Annotated[int, Ge(0)], "RNG seed of the MD"),
               tau_max=(POSITIVE, "MD run length, collisions per particle"),
               sample_every=(POSITIVE, "tau between MD samples"),
               tau_start=(Annotated[float, Ge(0)], "where the PDE and the linear theory start (a multiple of "
                                                   "sample_every, below tau_max)"),
               harmonics=(Annotated[int, Ge(1)], "coarse-graining keeps |k| <= harmonics * k_min"),
               snapshots=(list[float], "tau of side-by-side MD particles / PDE density maps (in (tau_start, tau_max])"),
               pde_models=(list[Literal[tuple(PDE_MODELS)]],
                           "transport models of the PDE: dilute (curve pde), enskog at the MD's density "
                           "(pde_enskog), dense (pde_dense: enskog with a closure diverging at random close packing)"),
               sonine=(Annotated[int, Interval(ge=1, le=3)], "Sonine terms of the PDE's transport coefficients (the "
                                                            "linear theories stay first Sonine)"),
               time_axis=(Literal[spontaneous.TIME_AXES],
                          "MD samples on a model's clock by collision count, by the measured T(tau)/T(tau_start), or "
                          "(energy) each model on its own clock: equal fall of the total kinetic energy per particle"),
               pde=(_comparison_pde(spontaneous.DEFAULTS["pde"]), "the PDE's options")))
def _spontaneous(scene, outdir, h5):
    return spontaneous.run_spontaneous(scene["spontaneous"], scene["model"]["alpha"], scene["initial"]["delta_star0"],
                                       h5, outdir, scene["name"])


# --- components with their own file --------------------------------------------------------------

def _md_keys():
    from ..md.scene import KEYS

    return KEYS


def _check_md(scene):
    from ..md.scene import md_section

    md_section(scene)


@component("md", doc="Event-driven MD (confgas.md.scene).", keys=_md_keys, check=_check_md, writes="md.h5", heavy=True)
def _md(scene, outdir):
    from ..md.scene import run_scene

    return run_scene(scene, outdir)


def _pde_keys():
    from ..pde.run import SCENE_KEYS

    return SCENE_KEYS


def _check_pde(scene):
    from ..pde import imex, schemes, solvers
    from ..pde.run import scene_config

    cfg = scene_config(scene)
    solvers.solver_for(cfg["scheme"], cfg.get("solver"))
    if cfg.get("density", 0.0) > 0 and not schemes.get(cfg["scheme"]).dense:
        raise ValueError(f"density = {cfg['density']!r}: scheme {cfg['scheme']!r} is dilute only; the Enskog "
                         f"equations are in the schemes {sorted(k for k, v in schemes.SCHEMES.items() if v.dense)}")
    if cfg.get("imex_scheme") is not None and cfg["imex_scheme"] not in imex.TABLEAUX:
        raise ValueError(f"pde.imex_scheme = {cfg['imex_scheme']!r}; allowed {sorted(imex.TABLEAUX)}")
    if not cfg["delta_star0"] < D_FAR:
        raise ValueError(f"delta_star0 = {cfg['delta_star0']!r} must be below d_far = {D_FAR:g}")
    if "fields" in cfg and not Path(cfg["fields"]).is_file():
        raise ValueError(f"pde.fields = {cfg['fields']!r}: no such file")


@component("pde", doc="Nonlinear PDE (confgas.pde.run); `alpha` and `delta_star0` default to `[model]` and "
                      "`[initial]`.", keys=_pde_keys, check=_check_pde, writes="pde.h5", heavy=True)
def _pde(scene, outdir):
    from ..pde.run import run_scene

    return run_scene(scene, outdir)


def _transport_keys():
    from . import transport_md as tm

    return _with_defaults(
        tm.DEFAULTS,
        alphas=(list[Annotated[float, Interval(gt=0, lt=1)]], "restitution coefficients"),
        N=(Annotated[int, Ge(16)], "disks per decay run"),
        density=(Annotated[float, Interval(gt=0, le=0.2)], "number density"),
        harmonics=(list[Annotated[int, Ge(1)]], "harmonics h of the imposed modes, k = 2 pi h/L"),
        amplitude=(Annotated[float, Interval(gt=0, le=0.5)], "imposed v_x amplitude, units v0"),
        seeds=(Annotated[int, Ge(2)], "seeds per alpha"),
        tau_equil=(POSITIVE, "collisions per particle to reach the steady state"),
        efolds=(POSITIVE, "run length in first-Sonine decay times of the lowest harmonic"),
        samples=(Annotated[int, Ge(4)], "samples per decay run"),
        steady_densities=(list[Annotated[float, Interval(gt=0, le=0.2)]],
                          "lower densities of steady-only runs, extrapolated to n -> 0"),
        steady_N=(Annotated[int, Ge(16)], "disks per steady-only run"),
        steady_seeds=(Annotated[int, Ge(2)], "seeds per steady-only density"))


_module_component(
    "transport_md",
    doc="Shear viscosity from the MD, transverse-mode decay (confgas.analysis.transport_md).",
    keys=_transport_keys, writes="transport_md.h5", heavy=True)


def _fluctuations_keys():
    from . import fluctuations as fl

    fh = fl.DEFAULTS["fh"]
    return _with_defaults(
        fl.DEFAULTS,
        alphas=(list[Annotated[float, Interval(gt=0, le=1)]], "restitution coefficients (1: equilibrium, Delta = 0)"),
        N=(Annotated[int, Ge(16)], "disks per MD run"),
        density=(Annotated[float, Interval(gt=0, le=0.5)], "number density n sigma^2"),
        seeds=(COUNT, "MD runs per alpha"),
        tau_equil=(POSITIVE, "collisions per particle to reach the steady state"),
        tau_run=(POSITIVE, "collisions per particle sampled per MD run (the FH runs as long, in s)"),
        sample_every=(POSITIVE, "collisions per particle between samples"),
        harmonics=(Annotated[int, Ge(1)], "wavevectors 2 pi (m_x, m_y)/L with 0 <= m_x, |m_y| <= harmonics"),
        lag_max=(POSITIVE, "longest lag of the time correlations, in s"),
        executor=(Literal[EXECUTORS], "where the runs go: local (process pool), serial, dask"),
        scheduler=(str | None, "dask scheduler address (none: a local cluster)"),
        workers=(Annotated[int, Ge(1)] | None, "parallel runs (default: one per core)"),
        fh=({"grid": (list[Annotated[int, Ge(1)]], fh["grid"], "[nx, ny] cells (>= 1 particle each)"),
             "scheme": (str, fh["scheme"], "the PDE's scheme: spectral (solver fluctuating, fixed dt) or weno "
                                           "(ssp-rk3-rkl2, adaptive steps; dt unused)"),
             "dt": (POSITIVE, fh["dt"], "time step in s"),
             "seeds": (COUNT, fh["seeds"], "FH runs per alpha"),
             "s_equil": (POSITIVE, fh["s_equil"], "s discarded from the uniform start"),
             "stress": (Annotated[float, Ge(0)], fh["stress"], "factor of the stress-noise covariance"),
             "heat": (Annotated[float, Ge(0)], fh["heat"], "factor of the heat-noise covariance"),
             "cooling": (Annotated[float, Ge(0)], fh["cooling"], "factor of the cooling noise"),
             "k_max": (POSITIVE, fh["k_max"], "noise only in the modes |k| <= k_max (1/l; default: all)")},
            "the fluctuating-hydrodynamics runs (docs/fluctuations.md)"))


_module_component(
    "fluctuations",
    doc="Structure factors and time correlations of the homogeneous state: MD ensembles "
        "against fluctuating hydrodynamics (confgas.analysis.fluctuations).",
    keys=_fluctuations_keys, writes="fluctuations.h5", heavy=True)


def _enskog_keys():
    from . import enskog_md as em

    return _with_defaults(
        em.DEFAULTS,
        alphas=(list[Annotated[float, Interval(gt=0, le=1)]], "restitution coefficients (1: equilibrium, Delta = 0)"),
        densities=(list[Annotated[float, Interval(gt=0, le=em.DENSITY_MAX)]], "number densities n sigma^2"),
        N=(Annotated[int, Ge(16)], "disks per state run"),
        seeds=(COUNT, "state runs per (alpha, density)"),
        tau_equil=(POSITIVE, "collisions per particle to reach the steady state"),
        tau_measure=(POSITIVE, "collisions per particle measured per state run"),
        samples=(Annotated[int, Ge(4)], "T, a2 samples per state run"),
        eta_N=(Annotated[int, Ge(16)], "disks per viscosity run (transverse-mode decay)"),
        eta_seeds=(COUNT, "viscosity runs per (alpha, density)"),
        harmonics=(list[Annotated[int, Ge(1)]], "harmonics h of the imposed modes, k = 2 pi h/L"),
        amplitude=(Annotated[float, Interval(gt=0, le=0.5)], "imposed v_x amplitude, units v0"),
        efolds=(POSITIVE, "viscosity run length in first-Sonine decay times of the lowest harmonic"),
        eta_samples=(Annotated[int, Ge(4)], "samples per viscosity run"),
        executor=(Literal[EXECUTORS], "where the runs go: local (process pool), serial, dask"),
        workers=(Annotated[int, Ge(1)] | None, "parallel runs (default: one per core)"))


_module_component(
    "enskog_md",
    doc="Finite density in the MD: steady T, a2, pressure (collisional virial), contact value "
        "and eta* against the dilute and the Enskog theory (confgas.analysis.enskog_md).",
    keys=_enskog_keys, writes="enskog_md.h5", heavy=True)


def _stability_keys():
    from . import stability as st

    return _with_defaults(
        st.DEFAULTS,
        alphas=(list[Annotated[float, Interval(gt=0, lt=1)]], "restitution coefficients"),
        densities=(list[Annotated[float, Interval(ge=0, le=0.6366)]], "number densities n sigma^2 (0: dilute)"),
        k=(list[POSITIVE], "wavenumbers, units 1/l"),
        starts=(list[Annotated[float, Interval(gt=0, le=D_FAR)]], "Delta*(0) of the homogeneous trajectories"),
        s_max=(POSITIVE, "final time s"),
        samples=(COUNT, "samples in [0, s_max]"))


_module_component(
    "stability",
    doc="Linear stability of the homogeneous states against density and k: transient growth "
        "along cooling and heating trajectories, steady-state rates (confgas.analysis.stability).",
    keys=_stability_keys, writes="stability.h5")


def _md_ensemble_keys():
    from . import md_ensemble as me

    return _with_defaults(
        me.DEFAULTS,
        alpha=(Annotated[float, Interval(gt=0, le=1)], "coefficient of normal restitution"),
        N=(Annotated[int, Ge(16)], "disks per member"),
        density=(Annotated[float, Interval(gt=0, le=0.5)], "number density n sigma^2"),
        delta_star0=(POSITIVE, "Delta*(0): Delta = delta_star0 sqrt(2) at T(0) = 1"),
        seeds=(COUNT, "members (seeds 0 .. seeds - 1)"),
        tau_max=(POSITIVE, "collisions per particle per member"),
        sample_every=(POSITIVE, "collisions per particle between samples"),
        k_max=(POSITIVE, "modes with |k| <= k_max (units 1/l; at least k_min)"),
        executor=(Literal[EXECUTORS], "where the members go: local (process pool), serial, dask"),
        workers=(Annotated[int, Ge(1)] | None, "parallel members (default: one per core)"))


_module_component(
    "md_ensemble",
    doc="An MD ensemble as one labelled dataset (seed x tau x k x field) of every mode with "
        "|k| <= k_max (confgas.analysis.md_ensemble).",
    keys=_md_ensemble_keys, writes="md_ensemble.h5", heavy=True)


# --- running -------------------------------------------------------------------------------------

@locks_folder("outdir")
def run_point(scene: dict, outdir) -> Path:
    """Run every component a validated scene without ``[sweep]`` names; ``outdir/run.h5`` holds
    the scene, the in-process components' results and links to the files of the others;
    ``outdir/summary.md`` says what was computed, in how long, and what was left out and why."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    done = []
    left_out = [f"{c.name}: not named in the scene "
                f"({'no MD or PDE kernel imported or compiled' if c.heavy else 'not run'})"
                for c in REGISTRY.values() if c.name not in scene]
    if not (scene.get("pde", {}).get("snapshot_every") or scene.get("spontaneous", {}).get("snapshots")):
        left_out.append("PDE field snapshots: not requested (mode amplitudes only)")
    named = [c for c in REGISTRY.values() if c.name in scene]
    with atomic_h5(outdir / "run.h5") as h5:
        write_parameters(h5, {"scene": json.dumps(scene)})
        for comp in (c for c in named if c.writes is None):
            start = time.perf_counter()
            figures = comp.run(scene, outdir, h5)
            done.append((comp.name, time.perf_counter() - start, [f.name for f in figures]))
        summarise(h5, outdir, done, left_out)
    for comp in (c for c in named if c.writes is not None):
        start = time.perf_counter()
        path = Path(comp.run(scene, outdir))
        done.append((comp.name, time.perf_counter() - start, [path.name]))
        with h5py.File(outdir / "run.h5", "r+") as h5:
            h5[comp.name] = h5py.ExternalLink(path.name, "/")
            summarise(h5, outdir, done, left_out)
    return outdir


def summarise(h5, outdir, done, left_out):
    """Write the summary (``done``: (component, seconds, files); ``left_out``: reasons) into the
    ``parameters`` of ``h5`` and ``outdir/summary.md``."""
    lines = ["computed:"] + [f"  {c}: {t:.2f} s -> {', '.join(files)}" for c, t, files in done]
    lines += ["left out:"] + [f"  {reason}" for reason in left_out]
    text = "\n".join(lines) + "\n"
    h5["parameters"].attrs["summary"] = text
    h5["parameters"].attrs["skipped"] = json.dumps([r.split(":")[0] for r in left_out if "not named" in r])
    write_text_atomic(outdir / "summary.md", text)
