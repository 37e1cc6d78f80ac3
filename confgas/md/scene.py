"""Run an MD scene (a parsed TOML dict) into ``outdir/md.h5`` plus PNG figures.

Scene keys (in a ``[md]`` table, or at the top level of the dict): :data:`KEYS`, rendered with
their types, ranges and defaults in docs/scenes.md.

The samples are taken on the tau schedule (collision counts ``round(tau N / 2)``), never on time.

One trajectory, many figures: the run file stores a fingerprint of every key that determines its
data (all but ``plots``, ``name``, ``description``, ``flush_every``, ``checkpoint_every``). Given
directories to ``reuse`` (the CLI passes the output directory and its siblings, e.g.
``out/md/fig5`` for ``out/md/fig6``), a scene whose fingerprint matches a finished ``md.h5``
there only draws its figures from that file.
"""

import copy
import json
import math
from pathlib import Path
from typing import Annotated, Literal

import h5py
import numpy as np
from annotated_types import Ge, Gt, Interval
from tqdm import tqdm

from .. import reuse
from ..io import open_run_file
from ..locks import locks_folder
from ..params import check_nonnegative, check_positive, check_range
from . import plots
from .engine import EDMD
from .initial import FIELDS, MAX_DENSITY, ImposedMode
from .storage import H5MDWriter, checkpoint_scene, read_checkpoint, write_checkpoint

POSITIVE = Annotated[float, Gt(0)]
# The [md] table: key -> (type, default, meaning); default ... = required, None = optional (absent
# unless given).  confgas.analysis builds the scene schema and docs/scenes.md from it.
KEYS = {
    "N": (Annotated[int, Ge(2)], ..., "number of disks"),
    "density": (Annotated[float, Interval(gt=0, le=MAX_DENSITY)], ..., "number density n (sigma = 1)"),
    "T0": (POSITIVE, 1.0, "initial temperature"),
    "alpha": (Annotated[float, Interval(gt=0, le=1)], ..., "restitution coefficient"),
    "delta_star0": (Annotated[float, Ge(0)], None,
                    "Delta / v0(0), v0(0) = sqrt(2 T0) (the seed's runs: 1e-4/sqrt 2); or `delta`"),
    "delta": (Annotated[float, Ge(0)], None, "Delta itself (give one of the two; default 0)"),
    "seed": (Annotated[int, Ge(0)], 0, "RNG seed of the initial state"),
    "tau_max": (POSITIVE, ..., "run length in collisions per particle"),
    "sample_every": (POSITIVE, 0.5, "tau between samples of the observables"),
    "snapshots": (list[Annotated[float, Ge(0)]], [], "tau at which positions and velocities are stored"),
    "checkpoint_every": (Annotated[float, Ge(0)], 50.0,
                         "tau between checkpoints `outdir/md_checkpoint.h5` (0: none)"),
    "flush_every": (Annotated[int, Ge(1)], 256,
                    "samples buffered between writes to disk: a run killed hard loses at most this many "
                    "samples (none on a Python exception); resumable from the last checkpoint either way"),
    "cell_size": (Annotated[float, Ge(1)], None, "minimal cell side, in [1, L/4] (default 0.2/n clamped "
                                                 "to that range)"),
    "plots": (list[Literal[tuple(plots.FIGURES)]], [],
              "figures: fig5 (u_x modes), fig6 (density modes), fig7 (first snapshot), fig8 (u_y modes), "
              "temperature (T/T0 with T_st)"),
    "mode": ({"field": (Literal[FIELDS], ..., "rho; w_par along k; w_perp along z x k; theta"),
              "amplitude": (float, ..., "velocities in units of v0(0); rho, theta relative, |.| < 1"),
              "direction": (Literal["x", "y"], "x", "direction of k"),
              "harmonic": (Annotated[int, Ge(1)], 1, "k = harmonic 2 pi / L")},
             None, "imposed mode `amplitude * cos(k.r)` at t = 0"),
    "name": (str, None, "name of the run"),
    "description": (str, None, "what the run is for"),
}


def md_section(scene):
    """The MD part of a scene dict, with defaults filled in and unknown keys refused."""
    md = dict(scene.get("md", scene))
    unknown = set(md) - set(KEYS)
    if unknown:
        raise ValueError(f"scene: unknown md keys {sorted(unknown)}; allowed {sorted(KEYS)}")
    if "delta" in md and "delta_star0" in md:
        raise ValueError("scene: give either delta or delta_star0, not both")
    for key, (_, default, _) in KEYS.items():
        if default is not ... and default is not None:
            md.setdefault(key, copy.deepcopy(default))
    if "delta_star0" in md:
        md["delta"] = md["delta_star0"] * math.sqrt(2 * check_positive("T0", md["T0"]))
    md.setdefault("delta", 0.0)
    for key in ("tau_max", "sample_every"):
        check_positive(key, md[key])
    check_nonnegative("checkpoint_every", md["checkpoint_every"])
    for tau in md["snapshots"]:
        check_range("snapshots", tau, 0.0, md["tau_max"])
    bad = set(md["plots"]) - set(plots.FIGURES)
    if bad:
        raise ValueError(f"scene: unknown plots {sorted(bad)}; allowed {sorted(plots.FIGURES)}")
    if "fig7" in md["plots"] and not md["snapshots"]:
        raise ValueError("scene: plot fig7 needs snapshots = [tau, ...]")
    if "mode" in md:
        ImposedMode(**md["mode"])
    return md


PRESENTATION_KEYS = ("plots", "name", "description", "flush_every", "checkpoint_every")


def fingerprint(md):
    """:func:`confgas.reuse.fingerprint` of the keys of an md section that determine the run file's data and of
    the engine's code (:mod:`confgas.md.engine` and what it imports; not the plots or the storage)."""
    data = {k: v for k, v in md.items() if k not in PRESENTATION_KEYS}
    return reuse.fingerprint(json.loads(json.dumps(data, sort_keys=True, default=str)),
                             code=[reuse.PACKAGE / "md" / "engine.py"])


def find_run(md, dirs):
    """A finished run file ``<dir>/md.h5`` with the fingerprint of ``md``, or None."""
    want = fingerprint(md)
    for path in (Path(d) / "md.h5" for d in dirs):
        try:
            with h5py.File(path, "r") as h5:
                stored = h5["parameters"].attrs.get("fingerprint")
        except (OSError, KeyError):
            stored = None
        if reuse.decide(f"MD run {path}", stored, want):
            return path
    return None


def _schedule(md, n):
    """Sorted collision counts with what to do there: {'sample', 'snapshot', 'checkpoint'}."""
    to_coll = lambda tau: int(round(tau * n / 2))  # noqa: E731
    todo = {}
    for tau in np.arange(0.0, md["tau_max"] + 1e-9, md["sample_every"]):
        todo.setdefault(to_coll(tau), set()).add("sample")
    for tau in md["snapshots"]:
        todo.setdefault(to_coll(tau), set()).add("snapshot")
    every = md["checkpoint_every"]
    for tau in np.arange(every, md["tau_max"] + 1e-9, every) if every > 0 else []:
        todo.setdefault(to_coll(tau), set()).add("checkpoint")
    return sorted(todo.items())


def build(md):
    """The :class:`EDMD` of a scene's md section, at t = 0."""
    mode = ImposedMode(**md["mode"]) if "mode" in md else None
    options = {"cell_size": md["cell_size"]} if "cell_size" in md else {}
    return EDMD.random(md["N"], md["density"], md["T0"], md["seed"], mode=mode,
                       alpha=md["alpha"], delta=md["delta"], **options)


def _check_restart(md, saved, tau, checkpoint):
    """Refuse to continue ``checkpoint`` (at ``tau``) with a scene other than its own ``saved``."""
    if saved is None:
        raise ValueError(f"restart: {checkpoint} records no scene, cannot check it against this one; "
                         "run without restart")
    now = json.loads(json.dumps(md, sort_keys=True))
    free = ("tau_max", "flush_every")  # neither changes the trajectory
    changed = sorted(k for k in set(now) | set(saved) if k not in free and now.get(k) != saved.get(k))
    if changed:
        raise ValueError(f"restart: the scene differs from the one of {checkpoint} in {changed} "
                         f"(checkpoint: {[saved.get(k) for k in changed]}, scene: {[now.get(k) for k in changed]}); "
                         "only tau_max may change")
    if md["tau_max"] < tau:
        raise ValueError(f"restart: tau_max = {md['tau_max']} is below the checkpoint's tau = {tau}")


def check_restartable(out):
    """Refuse a restart unless ``out`` holds an interrupted run with a checkpoint."""
    part, checkpoint, final = out / "md.h5.part", out / "md_checkpoint.h5", out / "md.h5"
    if part.exists() and checkpoint.exists():
        return
    if final.exists() and not part.exists():
        raise ValueError(f"restart: {final} is a finished run, there is nothing to continue (a finished "
                         "run is not extended); run without restart to reuse it (CLI: drop --restart; "
                         "--rerun runs it again)")
    raise ValueError(f"restart: no interrupted run with a checkpoint in {out} (md.h5.part and "
                     "md_checkpoint.h5); run without restart to start it")


@locks_folder("outdir")
def run_scene(scene: dict, outdir: Path, *, restart: bool = False, progress: bool = True, reuse=()) -> Path:
    """Run the MD of ``scene`` (see module docstring), write ``outdir/md.h5`` and the requested
    PNG figures; return the path of the HDF5 file.  If a finished run file in one of the ``reuse``
    directories has this scene's :func:`fingerprint`, only the figures are drawn, from that file,
    whose path is returned.

    With ``restart=True`` and an interrupted run in ``outdir`` (``md.h5.part`` and
    ``md_checkpoint.h5``), the run continues from the checkpoint, bit for bit.  The scene must
    be the one the checkpoint was written with (its md section is stored there), except that
    ``tau_max`` may change as long as it is not below the checkpoint's tau; otherwise, and if
    ``outdir`` holds a finished run or none, ``ValueError``.
    """
    md = md_section(scene)
    outdir = Path(outdir)
    path, checkpoint = outdir / "md.h5", outdir / "md_checkpoint.h5"
    if restart:
        check_restartable(outdir)
    existing = None if restart else find_run(md, reuse)
    if existing is not None:
        outdir.mkdir(parents=True, exist_ok=True)
        plots.draw(existing, md, outdir)
        return existing
    if restart:
        sim, counters = read_checkpoint(checkpoint)
        _check_restart(md, checkpoint_scene(checkpoint), sim.tau, checkpoint)
    else:
        sim, counters = build(md), {"samples": None, "snapshots": 0}
    with open_run_file(path, resume=restart) as h5:
        writer = H5MDWriter(h5, sim, {**md, "mode": md.get("mode"), "fingerprint": fingerprint(md)},
                            resume_samples=counters["samples"], resume_snapshots=counters["snapshots"],
                            flush_every=md["flush_every"])
        if restart:
            h5["parameters"].attrs["tau_max"] = md["tau_max"]
        with tqdm(total=md["tau_max"], initial=sim.tau, unit="tau", disable=not progress,
                  bar_format="{l_bar}{bar}| tau {n:.1f}/{total:.0f} [{elapsed}<{remaining}]") as bar:
            try:
                for target, actions in _schedule(md, sim.N):
                    if target <= sim.collisions and restart:
                        continue  # done before the checkpoint
                    sim.run(target - sim.collisions)
                    bar.update(sim.tau - bar.n)
                    if "sample" in actions:
                        writer.sample(sim)
                    if "snapshot" in actions:
                        writer.snapshot(sim)
                    if "checkpoint" in actions:
                        writer.flush()
                        write_checkpoint(checkpoint, sim, scene=md, samples=writer.n_samples,
                                         snapshots=writer.n_snapshots)
            finally:
                writer.flush()
    plots.draw(path, md, outdir)
    return path
