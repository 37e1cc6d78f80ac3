"""Sweeps: one scene run per value of a parameter, through the executor.

Scene table ``[sweep]``: :data:`KEYS` (docs/scenes.md).  The parameter must name a key of a
table the scene has, and every point is validated at load, before anything runs.

Each point runs the whole scene (without its ``[sweep]``) in ``outdir/sweep/<i>_<value>/`` as its
own task, so a crashed point is reported and rerun alone.  Inside a point, MD ensembles run
serially (the points themselves are the parallel tasks).  The summary figure plots, per field,
the discrepancies the point's comparison wrote (``rms_*`` and ``z2_*`` datasets of
``compare/imposed``), or for theory-only scenes nothing but the point list.  A sweep over
``spontaneous.seed`` is an ensemble: :mod:`.ensemble` adds its distributions (mean and spread over
seeds of MD and PDE, paired z-scores, peaks).
"""

import copy
import json
from typing import Annotated, Any, Literal

import h5py
from annotated_types import Ge, MinLen
from matplotlib.figure import Figure

from ..io import write_text_atomic
from . import ensemble
from .components import run_point
from .executor import EXECUTORS, Task, run_tasks
from .modes import FIELDS
from .schema import SceneError, hint

KEYS = {
    "parameter": (str, ..., 'dotted key of the scene to vary, "table.key" ("model.alpha", "imposed.amplitude", ...)'),
    "values": (Annotated[list[Any], MinLen(1)], ..., "one full scene run per value"),
    "executor": (Literal[EXECUTORS], "local", "where the points run"),
    "scheduler": (str, None, "address of a running Dask scheduler (executor dask)"),
    "workers": (Annotated[int, Ge(1)], None, "worker processes (default: one per core)"),
}


def check(scene, keys_of, validate) -> list[str]:
    """Problems of the scene's ``[sweep]``: a parameter that names no key of a table the scene has
    (``keys_of(table)``: its keys, or None for no such table), or a value whose point scene
    ``validate`` refuses."""
    parameter = scene["sweep"]["parameter"]
    table, _, key = parameter.partition(".")
    keys = keys_of(table)
    if not key or keys is None or table not in scene:
        return [f"sweep.parameter = {parameter!r}: the scene has no table [{table}] to vary"]
    if key not in keys:
        return [f"sweep.parameter = {parameter!r}: [{table}] has no key {key!r}; {hint(key, keys)}"]
    problems = []
    for i, value in enumerate(scene["sweep"]["values"]):
        try:
            validate(point_scene(scene, parameter, value))
        except SceneError as err:
            problems += [f"sweep.values[{i}] = {value!r}: {line}" for line in str(err).splitlines()]
    return problems


def point_scene(scene, parameter, value):
    """The scene of one point: the parameter set, no [sweep], MD ensembles serial."""
    sub = copy.deepcopy({k: v for k, v in scene.items() if k != "sweep"})
    table, _, key = parameter.partition(".")
    sub[table][key] = value
    if "imposed" in sub:
        sub["imposed"]["executor"] = "serial"
    sub["name"] = f"{scene['name']}_{key}{value}"
    return sub


def point_task(outdir, *, scene):
    """One point of a sweep, a validated scene (a task for
    :func:`~confgas.analysis.executor.run_tasks`) -> ``outdir/run.h5``."""
    return run_point(scene, outdir) / "run.h5"


def run_sweep(scene, outdir, validate):
    """Run every point (its scene checked by ``validate``); write ``outdir/sweep/tasks.json``,
    ``sweep.json`` and a summary figure."""
    sec = scene["sweep"]
    tasks = [Task(f"{i}_{v}", point_task, outdir / "sweep" / f"{i}_{v}",
                  dict(scene=validate(point_scene(scene, sec["parameter"], v))), expect="run.h5")
             for i, v in enumerate(sec["values"])]
    outcomes = run_tasks(tasks, executor=sec.get("executor", "local"), scheduler=sec.get("scheduler"),
                         workers=sec.get("workers"), report=outdir / "sweep" / "tasks.json")
    points = []
    for value, out in zip(sec["values"], outcomes):
        point = {"value": value, "status": out.status, "error": out.error}
        if out.status in ("ok", "skipped"):
            with h5py.File(out.path, "r") as h5:
                if "compare/imposed" in h5:
                    g = h5["compare/imposed"]
                    point.update({name: g[name][()].tolist() for name in g if name.startswith(("rms_", "z2_"))})
                if "compare/spontaneous" in h5:
                    g = h5["compare/spontaneous"]
                    point.update({f"{name}_{d}": g[f"k_{d}/{name}"][()].tolist() for d in "xy"
                                  for name in g[f"k_{d}"] if name.startswith("first_departure_")})
        points.append(point)
    write_text_atomic(outdir / "sweep.json", json.dumps({"parameter": sec["parameter"], "points": points}, indent=1))
    figure = outdir / f"{scene['name']}_sweep.png"
    _plot(sec["parameter"], points, figure)
    spontaneous = [o.path for o, p in zip(outcomes, points) if "first_departure_pde_x" in p]
    if sec["parameter"] == "spontaneous.seed" and len(spontaneous) >= 2:
        return [figure, *ensemble.summarise(spontaneous, outdir, scene["name"])]
    return [figure]


def _plot(parameter, points, path):
    failed = [str(p["value"]) for p in points if p["status"] == "failed"]
    title = f"sweep of {parameter}" + (f" (failed: {', '.join(failed)}; see sweep/tasks.json)" if failed else "")
    if any("first_departure_pde_x" in p for p in points):
        return _plot_departures(parameter, points, path, title)
    ok = [p for p in points if any(k.startswith("rms_") for k in p)]
    fig = Figure(figsize=(10, 3.8))
    axes = fig.subplots(1, 2)
    for j, f in enumerate(FIELDS):
        if ok:
            x = [p["value"] for p in ok]
            axes[0].plot(x, [p["rms_md_vs_linear"][j] for p in ok], "o-", color=f"C{j}", label=f)
            axes[0].plot(x, [p["rms_pde_vs_linear"][j] for p in ok], "s--", color=f"C{j}")
            if "z2_md_vs_linear" in ok[0]:
                axes[1].plot(x, [p["z2_md_vs_linear"][j] for p in ok], "o-", color=f"C{j}", label=f)
    axes[0].set_ylabel("rms difference / amplitude")
    axes[0].set_title("o: MD - linear,  s: PDE - linear", fontsize=9)
    axes[0].set_ylim(bottom=1e-5)   # below: round-off of fields the mode does not excite
    axes[1].set_ylabel("mean z^2, MD vs linear")
    axes[1].axhline(1, color="0.6", lw=0.8)
    for ax in axes:
        ax.set_xlabel(parameter)
        ax.set_yscale("log")
    fig.suptitle(title, fontsize=10)
    if ok:
        axes[0].legend(fontsize=8)
    else:
        axes[0].text(0.5, 0.5, "no comparison in this scene:\nsee each point's run.h5", ha="center",
                     transform=axes[0].transAxes)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def _plot_departures(parameter, points, path, title):
    """Spontaneous comparisons: first s at which PDE (squares) and linear theory (circles) leave
    the MD, per field and orientation, against the swept parameter."""
    ok = [p for p in points if "first_departure_pde_x" in p]
    fig = Figure(figsize=(10, 3.8))
    axes = fig.subplots(1, 2, sharey=True)
    for ax, d in zip(axes, "xy"):
        x = [p["value"] for p in ok]
        for j, f in enumerate(FIELDS):
            ax.plot(x, [p[f"first_departure_linear_{d}"][j] for p in ok], "o:", color=f"C{j}", label=f"{f} linear")
            ax.plot(x, [p[f"first_departure_pde_{d}"][j] for p in ok], "s-", color=f"C{j}", label=f"{f} PDE")
        ax.set_title(f"k along {d}", fontsize=9)
        ax.set_xlabel(parameter)
    axes[0].set_ylabel("first s with |X - MD| > 2 x noise")
    axes[1].legend(fontsize=7, ncol=2)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
