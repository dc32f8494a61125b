"""Kymographs of a continuum run: fields interpolated from a stretched grid to py-pde's uniform one."""

import numpy as np
import pytest

from hydro.grid import Grid
from lfo.core.errors import RunFileError
from lfo.analysis.kymograph import plot_kymographs, uniform_fields
from lfo.core.runfile import RunFileWriter
from lfo.core.scene import Scene

HEIGHT, CELLS, TIMES = 0.03, 40, np.linspace(0.0, 0.5, 11)


def n_exact(z, t):
    return 1e9 * (1 + 0.5 * np.sin(2 * np.pi * z / HEIGHT + 3 * t))


def write_run(path, grid, route="hydro"):
    """A continuum-like run file whose fields are known functions of z and t."""
    w = RunFileWriter.create(path, Scene.default(), route=route, fs=500.0)
    zc, zf = grid.centres, grid.faces
    w.append_block({"z_cm": np.zeros(3), "plate_z": np.zeros(3)})
    w.append_snapshots(TIMES, {"n": np.array([n_exact(zc, t) for t in TIMES]),
                               "u": np.array([0.1 * zf / HEIGHT - 0.05 + t for t in TIMES]),
                               "T": np.array([2e-8 * (zc / HEIGHT) ** 2 + 1e-9 * t for t in TIMES])})
    w.set_stats({"z_cells": zc, "z_faces": zf})
    return w.finish()


def test_linear_fields_are_exact_and_smooth_ones_within_the_interpolation_bound(tmp_path):
    grid = Grid.stretched(HEIGHT, CELLS, 20.0)
    data = uniform_fields(write_run(tmp_path / "h.h5", grid))
    assert data.interpolated and data.cells == CELLS and data.bounds == (0.0, HEIGHT)
    np.testing.assert_allclose(data.z, (np.arange(CELLS) + 0.5) * HEIGHT / CELLS)
    np.testing.assert_allclose(data.t, TIMES)
    # u is linear in z: linear interpolation between the faces is exact
    np.testing.assert_allclose(data.fields["u"], [0.1 * data.z / HEIGHT - 0.05 + t for t in TIMES], atol=1e-15)
    # n between two cell centres: error <= h^2/8 max|n''| with h the widest gap between centres
    # (outside the first and last centre np.interp holds the end value: a further h/2 max|n'|)
    h = np.max(np.diff(grid.centres))
    k = 2 * np.pi / HEIGHT
    inside = (data.z >= grid.centres[0]) & (data.z <= grid.centres[-1])
    error = np.abs(data.fields["n"] - [n_exact(data.z, t) for t in TIMES])
    assert error[:, inside].max() <= h**2 / 8 * 0.5e9 * k**2
    assert error.max() <= h**2 / 8 * 0.5e9 * k**2 + h * 0.5e9 * k


def test_uniform_grid_is_not_interpolated_and_the_plot_is_written(tmp_path):
    path = write_run(tmp_path / "u.h5", Grid.uniform(HEIGHT, CELLS))
    data = uniform_fields(path)
    assert not data.interpolated
    np.testing.assert_allclose(data.fields["n"], [n_exact(data.z, t) for t in TIMES], rtol=1e-12)
    plot_kymographs(path, tmp_path / "k.png")
    assert (tmp_path / "k.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_not_a_continuum_run(tmp_path):
    path = write_run(tmp_path / "p.h5", Grid.uniform(HEIGHT, CELLS), route="particles")
    with pytest.raises(RunFileError, match="kymographs need a continuum run"):
        uniform_fields(path)

