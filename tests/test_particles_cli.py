"""``lfo particles``: writes a complete run file; user errors end in one line, exit 2."""

import numpy as np

from lfo.app.cli import main
from lfo.core.runfile import RunFile
from lfo.core.scene import Scene


def test_particles_command_writes_a_run(tmp_path, capsys):
    out = tmp_path / "run.h5"
    assert main(["particles", "--duration", "0.1", "--out", str(out), "--snapshots", "10",
                 "--quiet"]) == 0
    assert "wrote" in capsys.readouterr().out
    with RunFile(out) as rf:
        assert rf.complete and rf.route == "particles"
        scene = rf.scene
        z = rf.timeseries("z_cm")
        assert len(z) == 50 and rf.fs == 500.0
        assert (z > 0).all() and (z < scene.container.height).all()
        np.testing.assert_allclose(
            rf.timeseries("plate_z"),
            scene.driving.amplitude * np.sin(scene.omega0 * np.arange(50) / 500.0), atol=1e-15)
        assert rf.snapshot("positions").shape == (5, scene.n_particles, 3)
        assert rf.stats["events_total"] > 0
    assert scene == Scene.default()


def test_particles_command_user_errors(tmp_path, capsys):
    out = tmp_path / "run.h5"
    assert main(["particles", "--duration", "0", "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error:") and "duration" in err and "\n" not in err
    assert main(["particles", "--duration", "1"]) == 2            # no --out
    assert main(["particles", "--resume", str(tmp_path / "missing.h5")]) == 2
    assert "no interrupted run" in capsys.readouterr().err
