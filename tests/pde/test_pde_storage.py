"""Field snapshots through py-pde's own storage: FileStorage reads them back, its plotting tools
work on them, and an interrupted run keeps them in the ``.part`` file."""

import h5py
import matplotlib.pyplot as plt
import numpy as np
import pde
import pytest

from confgas.pde.run import run_scene
from confgas.pde.storage import snapshots_path


def plane_wave_amplitude(f, box_x):
    """Complex amplitude A of f = Re(A exp(i k x)) at k = 2 pi/box_x, with numpy's FFT along x
    (cells centred at (i + 1/2) dx, hence the phase) averaged over y."""
    n = f.shape[0]
    return 2 * np.fft.fft(f, axis=0)[1].mean() / n * np.exp(-1j * np.pi / n)


def test_file_storage_reads_the_snapshots_back(short_run, short_scene):
    cfg = short_scene["pde"]
    (lx, ly), (nx, ny) = cfg["box"], cfg["grid"]
    with h5py.File(short_run / "pde.h5") as h5:
        s, modes = h5["pde/modes/time"][()], h5["pde/modes/value"][()]
        assert h5["pde"].attrs["snapshots"] == "pde_fields.h5"
    storage = pde.FileStorage(short_run / "pde_fields.h5")
    np.testing.assert_array_equal(storage.times[()], s[::cfg["snapshot_every"]])
    assert storage.grid == pde.CartesianGrid([[0, lx], [0, ly]], [nx, ny], periodic=True)
    first = storage[0]
    assert isinstance(first, pde.FieldCollection) and first.labels == ["rho", "w", "theta"]
    assert isinstance(first[1], pde.VectorField)
    # s = 0: the scene's plane waves, exact up to the round-off of primitive -> conservative -> primitive
    x, y = np.moveaxis(storage.grid.cell_coords, -1, 0)
    k, q = 2 * np.pi / lx, 2 * np.pi / ly
    np.testing.assert_allclose(first[0].data, 1e-3 * np.cos(k * x), rtol=0, atol=1e-15)
    np.testing.assert_allclose(first[1].data[0], -1e-3 * np.sin(k * x), rtol=0, atol=1e-15)
    np.testing.assert_allclose(first[2].data, -1e-3 * np.cos(q * y), rtol=0, atol=1e-15)
    # every snapshot is the state the mode series sampled at the same time (rho at k along x);
    # 1e-15: two sums of the same 128 numbers in different orders
    for i, field in enumerate(storage):
        want = modes[i * cfg["snapshot_every"], 0, 0]
        assert abs(plane_wave_amplitude(field[0].data, lx) - want) < 1e-15
    # the scaled units and the scene travel in the file's attributes (py-pde's info)
    assert "l = 1/(n_H sigma)" in storage.info["units"] and storage.info["fields"]["rho"] == "n/n_H - 1"
    assert storage.info["pde"]["alpha"] == 0.9 and storage.info["pde"]["scheme"] == "spectral"
    assert storage.info["parameters"]["pde"]["modes"] == cfg["modes"]
    assert storage.info["run_file"] == "pde.h5"


def test_plot_kymograph_of_the_snapshots(short_run):
    storage = pde.FileStorage(short_run / "pde_fields.h5")
    ref = pde.plot_kymograph(storage, field_index=0, action="none")
    image = ref.element.get_array()
    # time down the rows, rho along x at the middle cell row in y (py-pde's default cut "cut_0");
    # the raw data of py-pde's layout: data (time, component, x, y)
    with h5py.File(short_run / "pde_fields.h5") as h5:
        data = h5["data"][()]
    np.testing.assert_array_equal(image, data[:, 0, :, data.shape[3] // 2])
    assert ref.ax.get_ylabel() == "Time"
    plt.close(ref.ax.figure)


@pytest.mark.skipif(not pde.visualization.movies.Movie.is_available(), reason="ffmpeg not installed")
def test_pde_movie_of_the_snapshots(short_run, tmp_path):
    pde.movie(pde.FileStorage(short_run / "pde_fields.h5"), str(tmp_path / "fields.mp4"), progress=False)
    assert (tmp_path / "fields.mp4").stat().st_size > 1000


def test_interrupted_run_keeps_its_snapshots_in_the_part_file(failed_run):
    path, err = failed_run
    part = snapshots_path(path.with_name(path.name + ".part"))
    assert part.name == "g_fields.h5.part" and not snapshots_path(path).exists()
    storage = pde.FileStorage(part)
    times = storage.times[()]
    # snapshots every 2nd sample of 0.1 up to the failure (near s = 2.9)
    np.testing.assert_allclose(times, 0.2 * np.arange(len(times)), atol=1e-12)
    assert len(times) >= 5 and times[-1] <= err.time
    assert np.all(np.isfinite(storage.data[()]))


def test_run_without_snapshots_removes_a_stale_snapshot_file(tmp_path, short_scene):
    short_scene["pde"]["t_end"] = 0.5
    run_scene(short_scene, tmp_path)
    assert (tmp_path / "pde_fields.h5").exists()
    short_scene["pde"]["snapshot_every"] = 0
    run_scene(short_scene, tmp_path)
    assert not (tmp_path / "pde_fields.h5").exists() and not (tmp_path / "pde_fields.h5.part").exists()
    with h5py.File(tmp_path / "pde.h5") as h5:
        assert h5["pde"].attrs["snapshots"] == ""


def test_snapshots_path_names():
    assert snapshots_path("a/pde.h5").as_posix() == "a/pde_fields.h5"
    assert snapshots_path("a/pde.h5.part").as_posix() == "a/pde_fields.h5.part"
