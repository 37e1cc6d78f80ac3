"""Scenes: TOML files that say what to compute, and the runner that computes only that.

A scene has ``name``, ``description``, the tables ``[model]`` and ``[initial]``, one table per
component it wants computed (the :data:`~confgas.analysis.components.REGISTRY`: coefficients,
homogeneous, linear, imposed, spontaneous, md, pde, transport_md) and optionally ``[sweep]``.
Every table and key is validated at load (:func:`load_scene`), every sweep point included; the
reference of all keys, docs/scenes.md, is generated from the schema by :func:`reference`
(``write_reference()`` rewrites it).

Output, in one folder per run: ``run.h5`` with ``parameters/`` (the scene as JSON, package
versions), ``theory/<component>/`` datasets, and external links ``md`` and ``pde`` to the files
those components write (``md.h5``, ``pde.h5``); plus one PNG per component.  Components that a
scene does not name are neither imported nor compiled; ``run.h5`` lists them under
``parameters.attrs["skipped"]``.
"""

import copy
import json
import time
import tomllib
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Annotated, Literal

from annotated_types import Ge, Interval

from ..cli import apply_overrides
from ..io import atomic_h5, write_parameters
from ..locks import output_folder
from ..theory import D_FAR
from . import schema, sweep
from .components import REGISTRY, run_point, summarise

MODEL = {"alpha": (Annotated[float, Interval(gt=0, le=1)], None,
                   "coefficient of normal restitution (required by the theory components)"),
         "density": (Annotated[float, Interval(ge=0, le=0.6366)], 0.0,
                     "n sigma^2 of the theory components' Enskog theory (0: dilute; docs/enskog.md); the "
                     "comparisons take the MD's density from their own table")}
INITIAL = {
    "delta_star0": (Annotated[float, Interval(gt=0, le=D_FAR)], None,
                    "Delta*(0), up to d_far (below it for a PDE)"),
    "k": (Annotated[float, Ge(0)], None, "wavenumber of the imposed mode (units 1/l), k along x"),
    **{f: (complex, 0.0, f"initial amplitude of {f}") for f in ("rho", "w_par", "w_perp", "theta")},
    "w_par_reading": (Literal["literal", "W"], "literal",
                      "W: the given w_par is W = i omega_par (docs/hydrodynamics.md#linear-equations)"),
}
FIXED = {"model": ("The homogeneous state's parameter.", MODEL),
         "initial": ("Homogeneous state and imposed Fourier mode at s = 0.", INITIAL),
         "sweep": ("One full run of the scene per value of one key, each a task of its own "
                   "(confgas.analysis.sweep).", sweep.KEYS)}
PATHS = ("pde.fields",)   # keys holding a file name, resolved against the scene file's folder


def packaged_scenes() -> list[str]:
    """Names of the scenes shipped with confgas."""
    return sorted(p.name.removesuffix(".toml") for p in resources.files("confgas.scenes").iterdir()
                  if p.name.endswith(".toml"))


def load_scene(scene, overrides=()) -> dict:
    """A scene from a path, a packaged name, or a dict; validated, with defaults filled in
    (:class:`~confgas.analysis.schema.SceneError`, a ValueError, naming every bad key).

    ``overrides`` (``["table.key=value", ...]``, TOML values: the CLIs' ``--set``,
    :func:`confgas.cli.apply_overrides`) are applied to the raw tables before validation; relative
    file names (``pde.fields``) are resolved against the scene file's folder.
    """
    if isinstance(scene, dict):
        data, folder = copy.deepcopy(scene), None
    else:
        path = Path(scene)
        if not path.exists():
            packaged = resources.files("confgas.scenes") / f"{scene}.toml"
            if not packaged.is_file():
                raise ValueError(f"scene {scene!r}: no such file and no packaged scene of that name; "
                                 f"packaged: {', '.join(packaged_scenes())}")
            path = Path(str(packaged))
        data, folder = tomllib.loads(path.read_text()), path.resolve().parent
        data.setdefault("name", path.stem)
    apply_overrides(data, overrides)
    if folder is not None:
        for key in PATHS:
            table, name = key.split(".")
            if isinstance(data.get(table), dict) and isinstance(data[table].get(name), str):
                data[table][name] = str(folder / data[table][name])   # an absolute name stays as it is
    return validate(data)


def validate(data: dict) -> dict:
    """The scene ``data`` checked against the schema: unknown tables and keys, types and ranges,
    the keys each named component needs, each component's own check, every sweep point."""
    top = ("name", "description", *FIXED, *REGISTRY)
    problems = [f"unknown key {key!r} in the scene; {schema.hint(key, top)}" for key in data if key not in top]
    if problems:
        raise schema.SceneError("\n".join(problems))
    named = tuple(c for c in REGISTRY if c in data)
    scene = schema.validate(_scene_model(named), {"name": "scene", **data})
    for comp in (REGISTRY[c] for c in named):
        for key in comp.needs:
            table, name = key.split(".")
            if name not in scene.get(table, {}):
                problems.append(f"{key}: required by [{comp.name}] ({FIXED[table][1][name][2]})")
    if problems:
        raise schema.SceneError("\n".join(problems))
    for comp in (REGISTRY[c] for c in named if REGISTRY[c].check is not None):
        try:
            comp.check(scene)
        except ValueError as err:
            problems.append(f"[{comp.name}] {str(err).removeprefix('scene: ')}")
    if "sweep" in scene:
        problems += sweep.check(scene, _keys_of, validate)
    if problems:
        raise schema.SceneError("\n".join(problems))
    return scene


def _keys_of(table):
    """The keys of a scene table, None if there is no such table."""
    if table in FIXED:
        return list(FIXED[table][1])
    return list(REGISTRY[table].model.model_fields) if table in REGISTRY else None


@cache
def _fixed_model(table):
    return schema.table(table, FIXED[table][1])


@cache
def _scene_model(named: tuple):
    """The model of a scene naming the components ``named`` (the others' tables are not built,
    so their modules are not imported)."""
    keys = {"name": (str, ..., "output folder name (default: the file's stem)"),
            "description": (str, None, "what the scene is for")}
    fields = {t: (_fixed_model(t), None, "") for t in FIXED} | {c: (REGISTRY[c].model, None, "") for c in named}
    return schema.table("scene", keys | fields)


def run_scene(scene, outdir=None, overrides=()) -> Path:
    """Run every component the scene (:func:`load_scene` with ``overrides``) names, every point of
    its sweep; return the folder with ``run.h5``, ``summary.md`` and the figures."""
    scene = load_scene(scene, overrides)
    outdir = Path(outdir or Path("out") / scene["name"])
    if "sweep" not in scene:
        return run_point(scene, outdir)
    with output_folder(outdir):
        return _run_sweep_scene(scene, outdir)


def _run_sweep_scene(scene, outdir) -> Path:
    start = time.perf_counter()
    figures = sweep.run_sweep(scene, outdir, validate)
    with atomic_h5(outdir / "run.h5") as h5:
        write_parameters(h5, {"scene": json.dumps(scene)})
        summarise(h5, outdir, [("sweep", time.perf_counter() - start, [f.name for f in figures])],
                  [f"points: one full run each in sweep/ ({len(scene['sweep']['values'])} values)"])
    return outdir


def write_reference(path=None) -> Path:
    """Write :func:`reference` to ``path`` (default: docs/scenes.md of the source tree)."""
    path = Path(path or Path(__file__).resolve().parents[2] / "docs" / "scenes.md")
    path.write_text(reference())
    return path


def reference() -> str:
    """The scene reference (docs/scenes.md), generated from the schema."""
    parts = ["# Scene reference\n\n",
             "<!-- generated from the schema by confgas.analysis.scene.write_reference() "
             "(confgas/analysis/scene.py, components.py, confgas/md/scene.py, confgas/pde/run.py); do not edit -->\n\n",
             "A scene is a TOML file: `name` (output folder, default the file's stem), `description`, the tables "
             "below, and one table per component to compute; only the components named are run (and imported). "
             "Every key is checked at load, with every point of a `[sweep]`. Types are strict (`1` is a number, "
             "`true` is not); *optional* keys are left out unless given; a number or `[re, im]` is a complex "
             "amplitude. Overrides `table.key=value` (TOML values) apply before validation; `pde.fields` is "
             "relative to the scene file.\n\n## Tables\n\n"]
    parts += [schema.render_table(t, keys, doc) + "\n" for t, (doc, keys) in FIXED.items()]
    parts.append("## Components\n\n")
    for comp in REGISTRY.values():
        needs = f" Needs {', '.join(f'`{k}`' for k in comp.needs)}." if comp.needs else ""
        writes = f" Writes `{comp.writes}`, linked into `run.h5`." if comp.writes else ""
        parts.append(schema.render_table(comp.name, comp.keys(), comp.doc + needs + writes) + "\n")
    return "".join(parts).rstrip("\n") + "\n"

