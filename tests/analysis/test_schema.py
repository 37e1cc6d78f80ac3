"""The scene schema: every table and key validated at load, with messages that name the key."""

import ast
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from confgas.analysis import load_scene, packaged_scenes
from confgas.analysis import scene as scene_module

ROOT = Path(__file__).resolve().parents[2]


def fig4(**tables):
    """The packaged fig4 scene with ``tables`` merged into its tables."""
    sc = load_scene("fig4")
    for name, value in tables.items():
        sc[name] = {**sc.get(name, {}), **value}
    return sc


MD = dict(N=50, density=0.05, alpha=0.9, tau_max=1.0)
PDE = dict(t_end=1.0, box=[10.0, 10.0])


@pytest.mark.parametrize("scene, match", [
    ({"md": {k: v for k, v in MD.items() if k != "N"}}, r"md\.N: required \(number of disks"),
    ({"model": {"alpha": 0.9}, "linear": {}}, r"initial\.delta_star0: required by \[linear\]"),
    ({"model": {"alpha": 0.9}, "initial": {"delta_star0": 0.1}, "pde": {**PDE, "gird": [8, 8]}},
     r"unknown key 'gird' in \[pde\]; did you mean 'grid'\?"),
    ({"md": {**MD, "bogus": 1}}, r"unknown key 'bogus' in \[md\]; allowed: N, T0, alpha"),
    ({"md": {**MD, "tau_mx": 1}}, r"unknown key 'tau_mx' in \[md\]; did you mean 'tau_max'\?"),
    ({"md": {**MD, "delta": 0.1, "delta_star0": 0.1}}, "either delta or delta_star0"),
    ({"md": {**MD, "plots": ["fig9"]}}, r"md\.plots\.0 = 'fig9'.*'fig5'"),
    ({"md": {**MD, "mode": {"field": "w_perp", "amplitude": 0.1, "harmonc": 2}}},
     r"unknown key 'harmonc' in \[md\.mode\]; did you mean 'harmonic'\?"),
    ({"pde": PDE}, r"\[pde\] the PDE scene needs 'alpha'"),
    ({"model": {"alpha": 0.9}, "initial": {"delta_star0": 0.1}, "pde": {"box": [10.0, 10.0]}}, r"pde\.t_end: required"),
    ({"model": {"alpha": 0.9}, "initial": {"delta_star0": 0.1}, "pde": {**PDE, "scheme": "fv", "solver": "imex"}},
     "runge-kutta"),
    ({"model": {"alpha": 0.9}, "initial": {"delta_star0": 0.1}, "pde": {**PDE, "imex_scheme": "nosuch"}},
     r"pde\.imex_scheme = 'nosuch'; allowed \["),
    ({"model": {"alpha": 0.9}, "initial": {"delta_star0": 2.0}, "pde": PDE}, "below d_far = 2"),
    ({"transport_md": {"seeds": 1}}, r"transport_md\.seeds = 1"),
    ({"transport_md": {"alpha": [0.5]}}, r"did you mean 'alphas'\?"),
    ({"modle": {"alpha": 0.9}}, r"unknown key 'modle' in the scene; did you mean 'model'\?"),
])
def test_bad_tables_fail_at_load_naming_the_key(scene, match):
    with pytest.raises(ValueError, match=match):
        load_scene(scene)


@pytest.mark.parametrize("tables, match", [
    (dict(initial={"w_par_reading": "w"}), r"initial\.w_par_reading = 'w'.*'literal' or 'W'"),
    (dict(coefficients={"fields": ["a3"]}), r"coefficients\.fields\.0 = 'a3'.*'a2'"),
    (dict(linear={"samples": "many"}), r"linear\.samples = 'many': .*integer"),
    (dict(linear={"samples": 1.5}), r"linear\.samples = 1\.5"),
    (dict(linear={"s_max": -1}), r"linear\.s_max = -1: .*greater than 0"),
    (dict(model={"alpha": True}), r"model\.alpha = True"),
    (dict(initial={"rho": [1, 2, 3]}), r"initial\.rho"),
    (dict(sweep={"parameter": "linear.smax", "values": [1.0]}),
     r"sweep\.parameter = 'linear\.smax': \[linear\] has no key 'smax'; did you mean 's_max'\?"),
    (dict(sweep={"parameter": "pde.grid", "values": [1.0]}), r"no table \[pde\]"),
    (dict(sweep={"parameter": "linear.samples", "values": [10, 1]}), r"sweep\.values\[1\] = 1: linear\.samples = 1"),
    (dict(sweep={"parameter": "model.alpha", "values": [0.5, 1.5]}), r"sweep\.values\[1\] = 1\.5: model\.alpha"),
    (dict(sweep={"parameter": "initial.k", "values": []}), r"sweep\.values.*at least 1"),
    (dict(sweep={"parameter": "initial.k", "values": [0.1], "workers": 0}), r"sweep\.workers = 0"),
])
def test_bad_keys_and_sweeps_fail_at_load(tables, match):
    with pytest.raises(ValueError, match=match):
        load_scene(fig4(**tables))


def test_every_error_is_reported_at_once():
    with pytest.raises(ValueError) as err:
        load_scene(fig4(linear={"samples": 1, "s_max": -1.0}))
    assert "linear.samples" in str(err.value) and "linear.s_max" in str(err.value)


@pytest.mark.parametrize("name", packaged_scenes())
def test_loading_is_idempotent(name):
    sc = load_scene(name)
    assert load_scene(sc) == sc


def test_defaults_are_filled_and_absent_keys_stay_absent():
    sc = load_scene({"md": dict(MD)})
    assert sc["md"]["sample_every"] == 0.5 and sc["md"]["plots"] == []
    assert "delta" not in sc["md"] and "mode" not in sc["md"]      # md_section tells absent from given
    assert load_scene("fig4")["linear"]["rtol"] == 1e-10


def test_overrides_apply_before_validation():
    sc = load_scene("fig4", overrides=["linear.s_max=10", "initial.w_perp=[0, 1e-4]", 'linear.title="x"'])
    assert sc["linear"]["s_max"] == 10 and sc["initial"]["w_perp"] == [0, 1e-4] and sc["linear"]["title"] == "x"
    with pytest.raises(ValueError, match=r"unknown key 'smax' in \[linear\]; did you mean 's_max'\?"):
        load_scene("fig4", overrides=["linear.smax=10"])
    with pytest.raises(ValueError, match=r"linear\.s_max.*expected KEY=VALUE"):
        load_scene("fig4", overrides=["linear.s_max"])


def test_pde_fields_path_is_relative_to_the_scene_file(tmp_path, monkeypatch):
    folder = tmp_path / "scenes"
    folder.mkdir()
    (folder / "start.npz").write_bytes(b"")
    text = '[model]\nalpha = 0.9\n[initial]\ndelta_star0 = 0.1\n[pde]\nt_end = 1.0\nbox = [10.0, 10.0]\nfields = "{}"\n'
    (folder / "s.toml").write_text(text.format("start.npz"))
    monkeypatch.chdir(tmp_path)          # not the scene's folder
    assert load_scene(folder / "s.toml")["pde"]["fields"] == str(folder / "start.npz")
    (folder / "missing.toml").write_text(text.format("nosuch.npz"))
    with pytest.raises(ValueError, match=r"pde\.fields = '.*nosuch\.npz': no such file"):
        load_scene(folder / "missing.toml")


def test_reference_page_is_generated_from_the_schema():
    committed = (ROOT / "docs" / "scenes.md").read_text()
    assert committed == scene_module.reference(), "regenerate: confgas.analysis.scene.write_reference()"
    for key in ("gird", "bogus"):
        assert f"`{key}`" not in committed
    for key in ("`grid`", "`tau_max`", "`w_par_reading`", "`delta_star0`", "`executor`", "`harmonics`"):
        assert key in committed


def test_packaged_scenes_use_only_documented_keys():
    for path in (ROOT / "confgas" / "scenes").glob("*.toml"):
        load_scene(tomllib.loads(path.read_text()))


def _analysis_imports():
    """Module -> modules of confgas.analysis it imports (at top level or inside functions)."""
    graph = {}
    for path in (ROOT / "confgas" / "analysis").glob("*.py"):
        deps = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                deps |= {node.module} if node.module else {a.name for a in node.names}
        graph[path.stem] = deps & {p.stem for p in (ROOT / "confgas" / "analysis").glob("*.py")}
    return graph


def test_analysis_modules_import_no_cycle():
    graph, done = _analysis_imports(), set()

    def visit(mod, stack):
        assert mod not in stack, f"import cycle: {' -> '.join([*stack, mod])}"
        if mod not in done:
            for dep in graph[mod]:
                visit(dep, [*stack, mod])
            done.add(mod)

    for mod in graph:
        visit(mod, [])


def test_validating_an_md_scene_imports_no_pde():
    code = (f"import sys; from confgas.analysis import load_scene; load_scene({{'md': {MD!r}}}); "
            "print(sorted(m for m in sys.modules if m.startswith('confgas.pde')))")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert res.stdout.strip() == "[]"
