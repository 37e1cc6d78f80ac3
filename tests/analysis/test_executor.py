"""The executor: local processes and a local Dask cluster give identical results; failures are
reported per task and a rerun redoes only the missing ones."""

import json
import os

import h5py
import numpy as np
import pytest

from confgas import reuse
from confgas.analysis import load_scene, tasks
from confgas.analysis import sweep as sweep_module
from confgas.analysis.executor import Task, run_tasks


def failing_task(outdir, *, message):
    """Raises: a task that crashes (spawned workers import this module by the test's sys.path)."""
    raise RuntimeError(message)


def dying_task(outdir):
    """Kills its worker process outright, as a segfault or the OOM killer would."""
    os._exit(3)


def point(k, s_max=20.0):
    return dict(scene=load_scene(dict(name="p", model=dict(alpha=0.9),
                                      initial=dict(delta_star0=1e-3, k=k, rho=1e-3, w_perp=[0, 1e-4]),
                                      linear=dict(s_max=s_max, samples=5))))


def sweep(root):
    return [Task(f"k{k}", sweep_module.point_task, root / f"k{k}", point(k), expect="run.h5") for k in (0.1, 0.3)]


def read(path):
    with h5py.File(path) as h5:
        return h5["theory/linear/w_perp"][()], h5["theory/linear/rho"][()]


def test_local_and_serial_agree_and_failures_are_reported(tmp_path):
    tasks_ = sweep(tmp_path / "local") + [Task("bad", failing_task, tmp_path / "bad", dict(message="boom"))]
    out = run_tasks(tasks_, executor="local", workers=2, report=tmp_path / "tasks.json")
    assert [o.status for o in out] == ["ok", "ok", "failed"]
    assert "boom" in out[2].error
    assert json.loads((tmp_path / "tasks.json").read_text())[2]["status"] == "failed"
    serial = run_tasks(sweep(tmp_path / "serial"), executor="serial")
    for a, b in zip(out[:2], serial):
        for x, y in zip(read(a.path), read(b.path)):
            np.testing.assert_array_equal(x, y)
    # rerun: finished tasks are skipped, only the crashed one runs again
    again = run_tasks(tasks_, executor="serial")
    assert [o.status for o in again] == ["skipped", "skipped", "failed"]
    # ... unless a task is asked with other arguments: then its old output is not reused
    changed = [Task("k0.1", sweep_module.point_task, tmp_path / "local" / "k0.1", point(0.1, s_max=30.0),
                    expect="run.h5")]
    assert run_tasks(changed, executor="serial")[0].status == "ok"


def test_a_dead_worker_is_a_failed_task(tmp_path):
    out = run_tasks([Task("dies", dying_task, tmp_path / "d")] + sweep(tmp_path / "ok")[:1], executor="local",
                    workers=1)
    assert out[0].status == "failed" and "worker process died" in out[0].error


def test_dask_local_cluster_gives_identical_results(tmp_path):
    pytest.importorskip("distributed")
    local = run_tasks(sweep(tmp_path / "local"), executor="serial")
    dask = run_tasks(sweep(tmp_path / "dask"), executor="dask", workers=1)
    assert [o.status for o in dask] == ["ok", "ok"]
    for a, b in zip(local, dask):
        for x, y in zip(read(a.path), read(b.path)):
            np.testing.assert_array_equal(x, y)


def test_bad_executor(tmp_path):
    with pytest.raises(ValueError, match="executor"):
        run_tasks(sweep(tmp_path), executor="mpi")
    with pytest.raises(ValueError, match="unique"):
        run_tasks(sweep(tmp_path) * 2, executor="serial")


def test_a_code_change_invalidates_the_output(tmp_path, monkeypatch):
    module = tmp_path / "task_mod.py"
    module.write_text("def task(outdir):\n    (outdir / 'out.txt').write_text('1')\n    return outdir / 'out.txt'\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    import task_mod

    def run():
        return run_tasks([Task("t", task_mod.task, tmp_path / "t", expect="out.txt")], executor="serial")[0].status

    assert run() == "ok"
    assert run() == "skipped"
    module.write_text(module.read_text().replace("'1'", "'2'"))   # same function, new code
    assert run() == "ok"


def test_the_imported_package_sources_are_in_the_fingerprint():
    # the md task's code: the engine it imports is in its fingerprint, the PDE it never imports is not
    files = {p.relative_to(reuse.PACKAGE).as_posix() for p in reuse.code_files(tasks.md_task)}
    assert {"md/engine.py", "md/kernels.py", "md/collision.py", "analysis/tasks.py"} <= files
    assert "pde/weno.py" not in files
