"""Spatially sorted particle storage (particles.ordering, particles.engine.REORDER_MIN_N):
the outputs stay in the original particle order, the physics does not change, and a resumed
run sorts as the uninterrupted one did (bitwise)."""

import numpy as np
import pytest

from lfo.core.runfile import RunFile, RunFileWriter, part_path
from lfo.core.scene import Scene
from particles import engine as engine_module
from particles import event_loop as el
from particles.engine import Engine
from particles.initial_state import initial_state
from particles.ordering import morton_codes
from particles.simulate import simulate
from particles.system import system_from_scene
from test_particles_resume import assert_bitwise_equal, contents


def test_morton_codes_interleave_the_cell_bits():
    """Against a bit-by-bit interleave: bit b of cell index along axis a goes to bit 3b + a."""
    rng = np.random.default_rng(2)
    cells = rng.integers(0, 2**21, size=(200, 3))
    expected = [sum(((int(c[a]) >> b) & 1) << (3 * b + a) for a in range(3) for b in range(21))
                for c in cells]
    codes = morton_codes(cells + 0.5, (0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    assert [int(c) for c in codes] == expected


def test_sorted_storage_gives_the_same_column_in_the_original_order(monkeypatch):
    """The default column (300 grains) with and without the sort: the same collisions and the
    same positions per original grain to round-off grown by chaos after 0.02 s (a grain
    mixed up with another would be off by ~d)."""
    scene = Scene.default()
    pos0, vel0 = initial_state(scene)
    runs = []
    for min_n in (10**9, 0):
        monkeypatch.setattr(engine_module, "REORDER_MIN_N", min_n)
        engine = Engine(system_from_scene(scene), pos0, vel0)
        engine.run(0.02)
        runs.append((engine, engine.positions_at(0.02), engine.state()))
    (plain, (pos_a, vel_a), state_a), (sorted_, (pos_b, vel_b), state_b) = runs
    assert np.any(sorted_.number != np.arange(scene.n_particles))        # the storage was permuted
    assert np.all(plain.number == np.arange(scene.n_particles))
    assert plain.counts[el.EV_PAIR] == sorted_.counts[el.EV_PAIR] > 10 * scene.n_particles
    d = scene.grains.diameter
    assert np.max(np.abs(pos_a - pos_b)) < 1e-5 * d
    assert np.max(np.abs(vel_a - vel_b)) < 1e-5
    assert np.max(np.abs(state_a["vel"] - state_b["vel"])) < 1e-5


def test_resume_with_sorted_storage_is_bitwise_identical(tmp_path, monkeypatch):
    """The default column sorted at every checkpoint: a run cut after two checkpoints and
    resumed from the file (stored in the original order) equals the uninterrupted run."""
    monkeypatch.setattr(engine_module, "REORDER_MIN_N", 0)
    kw = dict(duration=0.2, snapshots_every=20, checkpoint_interval=0.05, progress=False)
    full = contents(simulate(Scene.default(), out=tmp_path / "full.h5", **kw))
    original = RunFileWriter.append_block
    calls = {"n": 0}

    def crash_on_third_block(self, *args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return original(self, *args, **kwargs)

    monkeypatch.setattr(RunFileWriter, "append_block", crash_on_third_block)
    with pytest.raises(KeyboardInterrupt):
        simulate(Scene.default(), out=tmp_path / "cut.h5", **kw)
    monkeypatch.setattr(RunFileWriter, "append_block", original)
    with RunFile(part_path(tmp_path / "cut.h5")) as rf:
        assert not rf.complete and len(rf.timeseries("z_cm")) > 0
    assert_bitwise_equal(full, contents(simulate(resume=tmp_path / "cut.h5", progress=False)))
