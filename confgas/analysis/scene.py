"""Scenes: TOML files that say what to compute, and the runner that computes only that.

Schema (every table optional except ``[model]`` when a theory component is named)::

    name = "fig4"                      # output folder name (default: the file's stem)
    description = "..."

    [model]
    alpha = 0.9                        # 0 < alpha <= 1

    [initial]                          # homogeneous state and imposed Fourier mode
    delta_star0 = 1e-3                 # Delta*(0) in (0, 2]
    k = 0.2                            # wavenumber (units 1/l), k along x
    rho = 1e-3                         # complex amplitudes: a number or [re, im]
    w_par = 1e-3
    w_perp = 1e-4
    theta = -1e-3
    w_par_reading = "literal"          # or "W": the given w_par is W = i omega_par (docs/hydrodynamics.md#linear-equations)

    [coefficients]                     # normal solutions vs Delta* (Figs. 1–2)
    delta_min = 1e-4
    delta_max = 0.5
    points = 500
    fields = ["a2"]                    # any of a2 da2 zeta eta kappa mu psi zeta1 nu_eta nu_kappa k_perp

    [homogeneous]                      # T_H(s), Delta*_H(s), tau(s)
    s_max = 100
    samples = 501

    [linear]                           # linear modes (Figs. 3–4)
    s_max = 400
    samples = 801
    rtol = 1e-10

    [imposed]                          # MD ensemble vs PDE vs linear theory: confgas.analysis.imposed
    [spontaneous]                      # MD trajectory -> PDE and linear: confgas.analysis.spontaneous
    [sweep]                            # one run per value of a key: confgas.analysis.sweep
    [md]                               # event-driven MD: keys of confgas.md.scene
    [pde]                              # nonlinear PDE: keys of confgas.pde.run

Output, in one folder per run: ``run.h5`` with ``parameters/`` (the scene as JSON, package
versions), ``theory/<component>/`` datasets, and external links ``md`` and ``pde`` to the files
those components write (``md.h5``, ``pde.h5``); plus one PNG per component.  Components that a
scene does not name are neither imported nor compiled; ``run.h5`` lists them under
``parameters.attrs["skipped"]``.
"""

import importlib
import json
import time
import tomllib
from importlib import resources
from pathlib import Path

import h5py

from ..io import atomic_h5, write_parameters, write_text_atomic
from ..params import check_alpha, check_int, check_nonnegative, check_positive, check_range
from . import imposed, spontaneous, sweep, theory_runs
from .pde_data import pde_options

THEORY = ("coefficients", "homogeneous", "linear")
EXTERNAL = {"md": "confgas.md.scene", "pde": "confgas.pde.run",   # component -> module with run_scene
            "transport_md": "confgas.analysis.transport_md"}
COMPARISONS = ("imposed", "spontaneous")   # MD + PDE + linear theory from one initial state
TOP_KEYS = {"name", "description", "model", "initial", "sweep", *THEORY, *EXTERNAL, *COMPARISONS}
DEFAULTS = {
    "coefficients": dict(delta_min=1e-4, delta_max=0.5, points=500, fields=["a2"], title=None),
    "homogeneous": dict(s_max=100.0, samples=501, title=None),
    "linear": dict(s_max=400.0, samples=801, rtol=1e-10, title=None),
}
SECTION_KEYS = {
    "model": {"alpha"},
    "initial": {"delta_star0", "k", "rho", "w_par", "w_perp", "theta", "w_par_reading"},
    **{comp: set(keys) for comp, keys in DEFAULTS.items()},
    "imposed": set(imposed.DEFAULTS),
    "spontaneous": set(spontaneous.DEFAULTS),
}


def packaged_scenes() -> list[str]:
    """Names of the scenes shipped with confgas."""
    return sorted(p.name.removesuffix(".toml") for p in resources.files("confgas.scenes").iterdir()
                  if p.name.endswith(".toml"))


def load_scene(scene) -> dict:
    """A scene from a path, a packaged name, or a dict; validated, with defaults filled in."""
    if isinstance(scene, dict):
        data = dict(scene)
    else:
        path = Path(scene)
        if not path.exists():
            packaged = resources.files("confgas.scenes") / f"{scene}.toml"
            if not packaged.is_file():
                raise ValueError(f"scene {scene!r}: no such file and no packaged scene of that name; "
                                 f"packaged: {', '.join(packaged_scenes())}")
            path = Path(str(packaged))
        data = tomllib.loads(path.read_text())
        data.setdefault("name", path.stem)
    return _validate(data)


def _validate(data: dict) -> dict:
    unknown = set(data) - TOP_KEYS
    if unknown:
        raise ValueError(f"scene: unknown keys {sorted(unknown)}; allowed {sorted(TOP_KEYS)}")
    data.setdefault("name", "scene")
    for sec, allowed in SECTION_KEYS.items():
        unknown = set(data.get(sec, {})) - allowed
        if unknown:
            raise ValueError(f"scene: unknown keys {sorted(unknown)} in [{sec}]; allowed {sorted(allowed)}")
    wanted = [c for c in (*THEORY, *COMPARISONS) if c in data]
    if wanted:
        if "alpha" not in data.get("model", {}):
            raise ValueError("scene: [model] alpha is required by the theory components")
        check_alpha(data["model"]["alpha"])
    for comp in wanted:
        data[comp] = {**DEFAULTS.get(comp, {}), **data[comp]}
    if "coefficients" in data:
        sec = data["coefficients"]
        check_positive("coefficients.delta_min", sec["delta_min"])
        check_range("coefficients.delta_max", sec["delta_max"], sec["delta_min"], 2.0, lo_open=True)
        check_int("coefficients.points", sec["points"], 2)
    for comp in ("homogeneous", "linear", *COMPARISONS):
        if comp in data:
            init = data.get("initial", {})
            check_range("initial.delta_star0", init.get("delta_star0", float("nan")), 0.0, 2.0, lo_open=True)
            if comp in DEFAULTS:
                check_positive(f"{comp}.s_max", data[comp]["s_max"])
                check_int(f"{comp}.samples", data[comp]["samples"], 2)
    if "linear" in data:
        check_nonnegative("initial.k", data.get("initial", {}).get("k", float("nan")))
    for comp in COMPARISONS:
        if comp in data:
            pde_options(data[comp].get("pde", {}), comp)
            # the PDE's reference needs Delta*(0) < d_far = 2 strictly
            check_range("initial.delta_star0", data["initial"]["delta_star0"], 0.0, 2.0, lo_open=True, hi_open=True)
    if "imposed" in data:
        imposed.check(data["imposed"])
    if "spontaneous" in data:
        spontaneous.check(data["spontaneous"])
    if "sweep" in data:
        sweep.check(data["sweep"], data)
    return data


def run_scene(scene, outdir=None) -> Path:
    """Run every component the scene names; return the folder with ``run.h5`` and figures.

    ``outdir/summary.md`` (also in ``run.h5`` as ``parameters.attrs["summary"]``) says what was
    computed, how long it took, and what was left out and why.
    """
    scene = load_scene(scene)
    outdir = Path(outdir or Path("out") / scene["name"])
    outdir.mkdir(parents=True, exist_ok=True)
    if "sweep" in scene:
        start = time.perf_counter()
        figures = sweep.run_sweep(scene, outdir)
        with atomic_h5(outdir / "run.h5") as h5:
            write_parameters(h5, {"scene": json.dumps(scene)})
            _summarise(h5, outdir, [("sweep", time.perf_counter() - start, [f.name for f in figures])],
                       [f"points: one full run each in sweep/ ({len(scene['sweep']['values'])} values)"])
        return outdir
    name, alpha = scene["name"], scene.get("model", {}).get("alpha")
    init = scene.get("initial", {})
    runners = {
        "coefficients": lambda h5: theory_runs.run_coefficients(scene["coefficients"], alpha, h5, outdir, name),
        "homogeneous": lambda h5: theory_runs.run_homogeneous(scene["homogeneous"], alpha, init, h5, outdir, name),
        "linear": lambda h5: theory_runs.run_linear(scene["linear"], alpha, init, h5, outdir, name),
        "imposed": lambda h5: imposed.run_imposed(scene["imposed"], alpha, init["delta_star0"], h5, outdir, name),
        "spontaneous": lambda h5: spontaneous.run_spontaneous(scene["spontaneous"], alpha, init["delta_star0"], h5,
                                                              outdir, name),
    }
    heavy = {"md", "pde", "imposed", "spontaneous"}     # the components that need MD or PDE kernels
    done = []
    left_out = [f"{c}: not named in the scene ({'no MD or PDE kernel imported or compiled' if c in heavy else 'not run'})"
                for c in (*runners, *EXTERNAL) if c not in scene]
    if not (scene.get("pde", {}).get("snapshot_every") or scene.get("spontaneous", {}).get("snapshots")):
        left_out.append("PDE field snapshots: not requested (mode amplitudes only)")
    with atomic_h5(outdir / "run.h5") as h5:
        write_parameters(h5, {"scene": json.dumps(scene)})
        for comp, runner in runners.items():
            if comp in scene:
                start = time.perf_counter()
                figures = runner(h5)
                done.append((comp, time.perf_counter() - start, [f.name for f in figures]))
        _summarise(h5, outdir, done, left_out)
    for comp, module_name in EXTERNAL.items():
        if comp in scene:
            start = time.perf_counter()
            module = importlib.import_module(module_name)   # imported (and compiled) only when named
            path = module.run_scene(scene, outdir)
            done.append((comp, time.perf_counter() - start, [Path(path).name]))
            with h5py.File(outdir / "run.h5", "r+") as h5:
                h5[comp] = h5py.ExternalLink(Path(path).name, "/")
                _summarise(h5, outdir, done, left_out)
    return outdir


def _summarise(h5, outdir, done, left_out):
    lines = ["computed:"] + [f"  {c}: {t:.2f} s -> {', '.join(files)}" for c, t, files in done]
    lines += ["left out:"] + [f"  {reason}" for reason in left_out]
    text = "\n".join(lines) + "\n"
    h5["parameters"].attrs["summary"] = text
    h5["parameters"].attrs["skipped"] = json.dumps([r.split(":")[0] for r in left_out if "not named" in r])
    write_text_atomic(outdir / "summary.md", text)
