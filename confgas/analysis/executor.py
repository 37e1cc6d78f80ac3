"""Run independent tasks (ensemble members, sweep points) locally or on a Dask cluster.

A task is a picklable top-level function called as ``fn(outdir=..., **kwargs)`` that writes its
own file(s) below ``outdir`` and returns the path of its main output.  :func:`run_tasks` skips
tasks whose output already exists and was made by the same function with the same arguments
and the same code (a fingerprint in ``outdir/task.json``, :mod:`confgas.reuse`: the function's name, its
arguments and the code it imports), so rerunning a sweep redoes only what crashed, is missing, was asked
differently or was made by other code;
records every failure instead of stopping the others, and writes ``tasks.json`` with one entry
per task (key, status, path, error, wall time).

Executors: ``"local"`` (a process pool, the default), ``"serial"`` (in this process, for
debugging) and ``"dask"`` (``dask.distributed``: ``scheduler`` is a scheduler address, or
``None`` for a :class:`~distributed.LocalCluster` started here).
"""

import json
import os
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field
from multiprocessing import get_context
from pathlib import Path

from .. import reuse
from ..io import write_text_atomic

EXECUTORS = ("local", "serial", "dask")


@dataclass
class Task:
    """One unit of work: ``fn(outdir=outdir, **kwargs)``, its output expected at ``expect``."""

    key: str
    fn: object
    outdir: Path
    kwargs: dict = field(default_factory=dict)
    expect: str | None = None      # file name below outdir that marks the task as done

    def fingerprint(self) -> str:
        """Hash of the function, its arguments and its code (what makes an existing output reusable)."""
        return reuse.fingerprint([self.fn.__module__, self.fn.__qualname__, self.kwargs], code=[self.fn])

    def done(self) -> bool:
        stamp = Path(self.outdir) / "task.json"
        saved = (self.expect is not None and (Path(self.outdir) / self.expect).exists() and stamp.exists())
        stored = json.loads(stamp.read_text()).get("fingerprint") if saved else None
        return reuse.decide(f"task {self.key} in {self.outdir}", stored, self.fingerprint())


@dataclass
class Outcome:
    key: str
    status: str                    # "ok", "failed" or "skipped" (output already there)
    path: str | None = None
    error: str | None = None
    seconds: float = 0.0


def _call(task: Task) -> Outcome:
    start = time.perf_counter()
    try:
        Path(task.outdir).mkdir(parents=True, exist_ok=True)
        path = task.fn(outdir=Path(task.outdir), **task.kwargs)
        write_text_atomic(Path(task.outdir) / "task.json",
                          json.dumps({"key": task.key, "fingerprint": task.fingerprint()}))
        return Outcome(task.key, "ok", str(path), None, time.perf_counter() - start)
    except Exception as err:   # noqa: BLE001 - a crashed task is reported, the others go on
        text = "".join(traceback.format_exception_only(type(err), err)).strip()
        return Outcome(task.key, "failed", None, text + "\n" + traceback.format_exc(limit=3),
                       time.perf_counter() - start)


def run_tasks(tasks, *, executor="local", scheduler=None, workers=None, report=None) -> list[Outcome]:
    """Run ``tasks``; return their outcomes in the order given (and write them to ``report``)."""
    if executor not in EXECUTORS:
        raise ValueError(f"executor = {executor!r}; allowed {EXECUTORS}")
    keys = [t.key for t in tasks]
    if len(set(keys)) != len(keys):
        raise ValueError("task keys must be unique")
    todo = [t for t in tasks if not t.done()]
    results = {t.key: Outcome(t.key, "skipped", str(Path(t.outdir) / t.expect)) for t in tasks if t.done()}
    if executor == "serial":
        results.update({t.key: _call(t) for t in todo})
    elif executor == "local" and todo:
        n = workers or min(len(todo), os.cpu_count() or 1)
        with ProcessPoolExecutor(n, mp_context=get_context("spawn")) as pool:
            futures = {pool.submit(_call, t): t.key for t in todo}
            for fut in as_completed(futures):
                try:
                    out = fut.result()
                except Exception as err:   # noqa: BLE001 - the worker process itself died
                    out = Outcome(futures[fut], "failed", None, f"worker process died: {type(err).__name__}: {err}")
                results[out.key] = out
    elif executor == "dask" and todo:
        results.update(_run_dask(todo, scheduler, workers))
    outcomes = [results[k] for k in keys]
    if report is not None:
        write_text_atomic(report, json.dumps([asdict(o) for o in outcomes], indent=1))
    return outcomes


def _run_dask(todo, scheduler, workers):
    try:
        from distributed import Client, LocalCluster
    except ImportError as err:   # pragma: no cover - dask is an optional extra
        raise ValueError("executor = 'dask' needs the 'dask' extra: pip install 'confgas[dask]'") from err
    if scheduler is None:
        cluster = LocalCluster(n_workers=workers or 2, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    else:
        cluster, client = None, Client(scheduler)
    try:
        futures = client.map(_call, todo, key=[f"confgas-{t.key}-{time.time_ns()}" for t in todo], pure=False)
        return {out.key: out for out in client.gather(futures)}
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
