"""``lfo export RUN.h5 --xyz``: extended XYZ that ase (and so OVITO, VMD) reads back exactly."""

import math

import ase.io
import numpy as np
import pytest

from lfo.app.cli import main
from lfo.core.runfile import RunFile
from lfo.core.scene import Scene
from particles.simulate import simulate

PROPERTIES = "Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    path = tmp_path_factory.mktemp("xyz") / "run.h5"
    return simulate(Scene.default(), out=path, duration=0.2, snapshots_every=20, progress=False)


def snapshots(path):
    with RunFile(path) as rf:
        return rf.scene, rf.snapshot_times, rf.snapshot("positions"), rf.snapshot("velocities")


def parse(path):
    """An independent reader: (comment lines, per-frame arrays) of a plain extended-XYZ file."""
    lines = path.read_text().splitlines()
    comments, frames = [], []
    i = 0
    while i < len(lines):
        n = int(lines[i])
        comments.append(lines[i + 1])
        rows = [line.split() for line in lines[i + 2:i + 2 + n]]
        frames.append((np.array([r[0] for r in rows]), np.array([r[1:] for r in rows], dtype=float)))
        i += 2 + n
    return comments, frames


def test_frames_read_back_with_ase_and_by_hand(run, tmp_path, capsys):
    out = tmp_path / "out.xyz"
    assert main(["export", str(run), "--xyz", str(out)]) == 0
    scene, times, pos, vel = snapshots(run)
    assert capsys.readouterr().out.strip() == f"wrote {out}: {len(times)} frames"
    assert len(times) == 5

    images = ase.io.read(out, index=":", format="extxyz")
    assert len(images) == len(times)
    a0 = scene.driving.amplitude
    for k, atoms in enumerate(images):
        assert atoms.info["Time"] == pytest.approx(times[k], abs=1e-12)
        assert atoms.info["plate_z"] == pytest.approx(a0 * math.sin(scene.omega0 * times[k]), abs=1e-12)
        np.testing.assert_allclose(atoms.positions, pos[k], atol=1e-8, rtol=0)   # %16.8f
        np.testing.assert_allclose(atoms.arrays["velo"], vel[k], atol=1e-8, rtol=0)
        np.testing.assert_allclose(atoms.arrays["radius"], scene.grains.diameter / 2)
        np.testing.assert_allclose(atoms.cell.lengths(), [scene.container.width_x, scene.container.width_y,
                                                          scene.container.height + a0])
        assert list(atoms.pbc) == [False, False, False]
        np.testing.assert_allclose(atoms.info["Origin"], [0.0, 0.0, -a0])

    comments, frames = parse(out)
    for k, (comment, (species, values)) in enumerate(zip(comments, frames)):
        assert PROPERTIES in comment and 'pbc="F F F"' in comment and "Lattice=" in comment
        assert set(species) == {"X"}
        np.testing.assert_allclose(values[:, 0:3], pos[k], atol=1e-8, rtol=0)
        np.testing.assert_allclose(values[:, 3:6], vel[k], atol=1e-8, rtol=0)


def test_millimetres_and_every_other_frame(run, tmp_path):
    out = tmp_path / "mm.xyz"
    assert main(["export", str(run), "--xyz", str(out), "--unit", "mm", "--every", "2", "--species", "Fe"]) == 0
    _, times, pos, _ = snapshots(run)
    images = ase.io.read(out, index=":", format="extxyz")
    assert [a.info["Time"] for a in images] == pytest.approx(times[::2])
    assert set(images[0].get_chemical_symbols()) == {"Fe"}
    np.testing.assert_allclose(images[1].positions, 1e3 * pos[2], atol=1e-8, rtol=0)
    np.testing.assert_allclose(images[0].arrays["radius"], 0.5)


def test_user_errors_leave_nothing_behind(run, tmp_path, capsys):
    out = tmp_path / "x.xyz"
    no_snaps = simulate(Scene.default(), out=tmp_path / "bare.h5", duration=0.05, progress=False)
    for argv, message in ((["export", str(no_snaps), "--xyz", str(out)], "holds no snapshots"),
                          (["export", str(run)], "--xyz OUT.xyz"),
                          (["export", str(run), "--xyz", str(out), "--species", "Steel"], "not a chemical symbol"),
                          (["export", str(run), "--xyz", str(out), "--every", "0"], "--every 0")):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: ") and message in err and err.count("\n") == 1
    assert not list(tmp_path.glob("x.xyz*"))
