"""The movie of a spontaneous comparison, on a tiny real run (MD N = 300, PDE 16^2)."""

import numpy as np
import pde
import pytest
from matplotlib.animation import FFMpegWriter
from PIL import Image

from confgas.analysis import load_scene, run_scene
from confgas.analysis.__main__ import main
from confgas.analysis.movie import load_frames, spontaneous_movie


@pytest.fixture(scope="module")
def spontaneous_run(tmp_path_factory):
    sc = load_scene("compare_spontaneous")
    sc["spontaneous"].update(N=300, tau_max=6, tau_start=2, harmonics=2, pde={"grid": [16, 16]}, snapshots=[4, 6])
    return run_scene(sc, tmp_path_factory.mktemp("spontaneous"))


def test_frames_pair_pde_snapshots_with_md_particles(spontaneous_run):
    frames = load_frames(spontaneous_run)
    storage = pde.FileStorage(spontaneous_run / "pde" / "pde_fields.h5")
    assert len(frames.tau) == len(storage) > 10
    # the PDE starts from the MD at tau_start = 2 and runs to tau_max = 6 (s -> tau of the comparison)
    assert frames.tau[0] == pytest.approx(2.0, abs=1e-9) and frames.tau[-1] == pytest.approx(6.0, abs=1e-6)
    np.testing.assert_allclose(frames.md_tau, [2.0, 4.0, 6.0], atol=1e-12)     # tau_start and the snapshots
    # MD positions converted to l = 1/(n sigma) fill the PDE's box (the same box in two files and units)
    assert frames.md_positions.shape == (3, 300, 2)
    assert np.all(frames.md_positions >= 0) and np.all(frames.md_positions < np.array(frames.box))
    assert frames.md_positions.max() > 0.95 * max(frames.box)
    # coarse-graining keeps the particle number exactly: mean n/n_H = 1 (round-off)
    assert frames.density[0].mean() == pytest.approx(1.0, abs=1e-12)


def test_gif_movie_has_one_frame_per_used_snapshot(spontaneous_run, tmp_path):
    n = len(pde.FileStorage(spontaneous_run / "pde" / "pde_fields.h5"))
    path = spontaneous_movie(spontaneous_run, tmp_path / "m.gif", every=20, progress=False)
    with Image.open(path) as im:
        assert im.n_frames == len(range(0, n, 20))
        im.seek(0)
        first = np.asarray(im.convert("RGB"), dtype=int)
        im.seek(im.n_frames - 1)
        last = np.asarray(im.convert("RGB"), dtype=int)
    assert first.shape[1] > 2 * first.shape[0]          # three panels side by side
    assert np.abs(first - last).sum() > 0               # frames differ (fields, titles)
    assert not list(tmp_path.glob("*.tmp.*"))


@pytest.mark.skipif(not FFMpegWriter.isAvailable(), reason="ffmpeg not installed")
def test_mp4_movie(spontaneous_run, tmp_path):
    path = spontaneous_movie(spontaneous_run, tmp_path / "m.mp4", every=20, progress=False)
    assert path.stat().st_size > 1000


def test_movie_bad_input(spontaneous_run, tmp_path, monkeypatch):
    with pytest.raises(ValueError, match="suffix"):
        spontaneous_movie(spontaneous_run, tmp_path / "m.avi", progress=False)
    with pytest.raises(ValueError, match="fps"):
        spontaneous_movie(spontaneous_run, tmp_path / "m.gif", fps=0, progress=False)
    with pytest.raises(ValueError, match="every"):
        load_frames(spontaneous_run, every=0)
    with pytest.raises(FileNotFoundError, match="snapshots"):
        load_frames(tmp_path)
    monkeypatch.setattr(FFMpegWriter, "isAvailable", classmethod(lambda cls: False))
    with pytest.raises(RuntimeError, match="ffmpeg"):
        spontaneous_movie(spontaneous_run, tmp_path / "m.mp4", progress=False)
    assert spontaneous_movie(spontaneous_run, every=50, progress=False).suffix == ".gif"   # the default without


def test_cli_movie(spontaneous_run, tmp_path, capsys):
    assert main(["movie", str(spontaneous_run), "--out", str(tmp_path / "c.gif"), "--every", "50"]) == 0
    assert (tmp_path / "c.gif").stat().st_size > 1000 and "c.gif" in capsys.readouterr().out
    assert main(["movie", str(tmp_path), "--out", str(tmp_path / "d.gif")]) == 2
    assert "snapshots" in capsys.readouterr().err
