"""The command-line convention of python -m confgas, confgas.md, confgas.pde and confgas.analysis
(confgas.cli): overrides, one-line errors with one exit status, out/<scene name>/, fast --help,
list, run paper, and md --restart on a finished run."""

import subprocess
import sys
import time
from pathlib import Path

import h5py
import pytest

from confgas import cli

TOOLS = ["confgas", "confgas.md", "confgas.pde", "confgas.analysis"]
HEAVY = ("numba", "scipy", "pde", "h5py", "matplotlib")


def test_overrides_are_dotted_toml_keys():
    scene = {"model": {"alpha": 0.9}, "imposed": {"seeds": 4}}
    cli.apply_overrides(scene, ["model.alpha=0.8", "imposed.pde = {grid = [8, 8]}", 'name="x"'])
    assert scene == {"model": {"alpha": 0.8}, "imposed": {"seeds": 4, "pde": {"grid": [8, 8]}}, "name": "x"}


def test_a_tools_own_keys_go_to_its_table_or_the_top_level():
    scene = {"md": {"N": 100, "mode": {"field": "rho", "amplitude": 0.1}}}
    cli.apply_overrides(scene, ["N=50", "md.tau_max=4", "mode.amplitude=0.2"], table="md")
    assert scene == {"md": {"N": 50, "tau_max": 4, "mode": {"field": "rho", "amplitude": 0.2}}}
    flat = {"alpha": 0.9, "t_end": 5.0}
    assert cli.apply_overrides(flat, ["pde.t_end=1.0", "grid=[8,8]"], table="pde") == \
        {"alpha": 0.9, "t_end": 1.0, "grid": [8, 8]}


@pytest.mark.parametrize("item, match", [("N", "expected KEY=VALUE"), ("=3", "expected KEY=VALUE"),
                                         ("scheme=fd", "strings need quotes"), ("grid=[8,", "not a TOML")])
def test_bad_overrides_are_refused(item, match):
    with pytest.raises(ValueError, match=match):
        cli.apply_overrides({}, [item])


def main_of(tool):
    """The ``main`` of a tool's ``__main__`` module."""
    import importlib

    return importlib.import_module(f"{tool}.__main__").main


def exit_status(tool, args):
    """Exit status of ``python -m tool args``, run in this process (argparse exits by SystemExit)."""
    try:
        return main_of(tool)(args)
    except SystemExit as done:
        return done.code


@pytest.mark.parametrize("args", [
    ["confgas", "run", "nope"],
    ["confgas", "run", "fig2", "--set", "coefficients.points=1"],
    ["confgas", "bogus"],
    ["confgas.md", "nope"],
    ["confgas.md", "seed", "--set", "N"],
    ["confgas.md", "seed", "--set", "bogus=1", "--out", "{tmp}"],
    ["confgas.pde", "nope.toml"],
    ["confgas.pde", "--set", "t_end=1", "--out", "{tmp}"],
    ["confgas.analysis", "movie", "{tmp}"],
    ["confgas.analysis", "report", "--bogus"],
])
def test_bad_input_gives_one_line_and_exit_status_2(args, tmp_path, capsys):
    tool, *rest = (a.format(tmp=tmp_path) for a in args)
    assert exit_status(tool, rest) == cli.EXIT_ERROR == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and f"python -m {tool}: error: " in err, err


def test_bad_input_in_a_process_prints_no_traceback(tmp_path):
    res = subprocess.run([sys.executable, "-m", "confgas.md", "seed", "--set", "N=1", "--out", str(tmp_path)],
                         capture_output=True, text=True)
    assert res.returncode == 2 and res.stderr.count("\n") == 1 and "N" in res.stderr, res.stderr


def test_confgas_debug_shows_the_traceback(tmp_path):
    env = {**__import__("os").environ, "CONFGAS_DEBUG": "1"}
    res = subprocess.run([sys.executable, "-m", "confgas.md", "seed", "--set", "N=1", "--out", str(tmp_path)],
                         capture_output=True, text=True, env=env)
    assert res.returncode != 0 and "Traceback (most recent call last)" in res.stderr, res.stderr


def test_confgas_log_info_tells_every_reuse(tmp_path):
    env = {**__import__("os").environ, "CONFGAS_LOG": "INFO"}
    scene = tmp_path / "tiny.toml"
    scene.write_text(TINY_MD)
    args = [sys.executable, "-m", "confgas.md", str(scene), "--out", str(tmp_path / "out")]
    subprocess.run(args, capture_output=True, text=True, env=env, check=True)
    res = subprocess.run(args, capture_output=True, text=True, env=env)   # the same run again: reused
    assert "confgas.reuse: reuse MD run" in res.stderr, res.stderr
    env["CONFGAS_LOG"] = "LOUD"
    res = subprocess.run(args, capture_output=True, text=True, env=env)
    assert res.returncode == 2 and "CONFGAS_LOG" in res.stderr


TINY_MD = '[md]\nN = 40\ndensity = 0.05\nalpha = 0.9\ntau_max = 2\nsample_every = 1\ncheckpoint_every = 1\n'


def test_default_output_is_out_scene_name(tmp_path, monkeypatch):
    """The scene's name key, else its file stem, below out/ of the working directory."""
    monkeypatch.chdir(tmp_path)
    Path("tiny.toml").write_text(TINY_MD)
    Path("flow.toml").write_text("alpha = 0.9\ndelta_star0 = 1e-3\n[pde]\nt_end = 0.5\ngrid = [8, 8]\n"
                                 "k0 = 0.2\nprogress = false\nmodes = [{k = 0.2, rho = 1e-3}]\n")
    Path("coef.toml").write_text('name = "coefs"\n[model]\nalpha = 0.8\n[coefficients]\npoints = 5\n')
    for tool, args in (("confgas.md", ["tiny.toml", "--quiet"]), ("confgas.pde", ["flow.toml"]),
                       ("confgas", ["run", "coef.toml"])):
        assert exit_status(tool, args) == 0
    assert Path("out/tiny/md.h5").exists() and Path("out/flow/pde.h5").exists() and Path("out/coefs/run.h5").exists()


def test_md_restart_of_a_finished_run_refuses_and_leaves_it(tmp_path, capsys):
    from confgas.md.__main__ import main

    scene, out = tmp_path / "tiny.toml", tmp_path / "run"
    scene.write_text(TINY_MD)
    assert main([str(scene), "--out", str(out), "--quiet"]) == 0
    before = (out / "md.h5").stat().st_mtime_ns
    assert main([str(scene), "--set", "tau_max=3", "--out", str(out), "--quiet", "--restart"]) == 2
    assert "is a finished run" in capsys.readouterr().err
    assert (out / "md.h5").stat().st_mtime_ns == before
    assert main([str(scene), "--out", str(tmp_path / "empty"), "--quiet", "--restart"]) == 2
    assert "no interrupted run" in capsys.readouterr().err


# Bound on the wall time of --help in a fresh interpreter.  Target 0.3 s on an idle machine
# (measured 0.10-0.12 s, of which ~0.03 s is the interpreter); the suite runs beside other jobs
# on 2 cores, so accept 1.0 s: still half of the ~2 s that importing numba, scipy and py-pde
# costs, which is what this guards against (the import check below is the exact one).
HELP_SECONDS = 1.0


@pytest.mark.parametrize("tool", TOOLS)
def test_help_is_fast_and_imports_no_solver(tool):
    code = (f"import runpy, sys; sys.argv = ['{tool}', '--help']\n"
            f"try: runpy.run_module('{tool}', run_name='__main__', alter_sys=True)\n"
            f"except SystemExit as done: assert done.code == 0\n"
            f"print(sorted(m for m in {HEAVY!r} if m in sys.modules), file=sys.stderr)")
    start = time.perf_counter()
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    elapsed = time.perf_counter() - start
    assert res.returncode == 0 and "usage: python -m" in res.stdout, res.stderr
    assert res.stderr.strip() == "[]", f"{tool} --help imported {res.stderr}"
    assert elapsed < HELP_SECONDS


@pytest.mark.parametrize("tool", TOOLS)
def test_help_says_what_the_tool_does(tool, capsys):
    assert exit_status(tool, ["--help"]) == 0
    text = capsys.readouterr().out
    description = text.split("\n\n")[1]            # after the usage lines
    assert "``" not in text and ":mod:" not in text and ":func:" not in text
    assert len(description.split()) > 8, description
    assert "--set KEY=VALUE" in text and "exit status 2" in text


@pytest.mark.parametrize("tool", TOOLS)
def test_list_shows_every_packaged_scene(tool, capsys):
    assert exit_status(tool, ["list"]) == 0
    listed = set()
    for line in capsys.readouterr().out.splitlines():
        if line.startswith("python -m"):
            folder = line.split("(confgas/")[1].rstrip(")")
        else:
            listed.add((folder, line.split()[0]))
    root = Path(cli.__file__).parent
    expected = {(folder, p.stem) for folder in cli.FOLDERS for p in (root / folder).glob("*.toml")}
    assert listed == expected | {("scenes", "paper")} and len(expected) >= 16


def test_run_paper_draws_figures_1_to_8_from_one_md_run(tmp_path, capsys):
    from confgas.__main__ import main

    assert main(["run", "paper", "--out", str(tmp_path)]) == 0
    pngs = {p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*.png")}
    assert {"fig1/fig1_coefficients.png", "fig2/fig2_coefficients.png", "fig3/fig3_linear.png",
            "fig4/fig4_linear.png", "seed/fig5.png", "seed/fig6.png", "seed/fig7.png", "seed/fig8.png"} <= pngs
    assert sorted(tmp_path.rglob("md.h5")) == [tmp_path / "seed" / "md.h5"]          # one MD trajectory
    with h5py.File(tmp_path / "seed" / "md.h5") as h5:
        assert h5["parameters"].attrs["N"] == 2000 and h5["parameters"].attrs["tau_max"] == 400
    assert "Wall time" in (tmp_path / "summary.md").read_text()
    assert main(["run", "paper", "--set", "model.alpha=0.5"]) == 2


def test_pde_fields_file_is_found_beside_the_scene(tmp_path, monkeypatch):
    """A relative ``fields`` name in a scene file means the file beside it, from any working
    directory (a --set value stays relative to the working directory)."""
    import numpy as np

    scenes = tmp_path / "scenes"
    scenes.mkdir()
    np.savez(scenes / "start.npz", rho=np.full((8, 8), 1e-3), w_x=np.zeros((8, 8)), w_y=np.zeros((8, 8)),
             theta=np.zeros((8, 8)))
    (scenes / "from_fields.toml").write_text('alpha = 0.9\ndelta_star0 = 1e-3\n[pde]\nt_end = 0.2\nk0 = 0.2\n'
                                             'grid = [8, 8]\nprogress = false\nfields = "start.npz"\n')
    monkeypatch.chdir(tmp_path)
    assert exit_status("confgas.pde", ["scenes/from_fields.toml"]) == 0
    assert Path("out/from_fields/pde.h5").exists()
