"""One drive-step protocol per sweep (lfo.app.sweep.file.PROTOCOL): the mode-timescales tasks run the protocol the
timescales tasks run, whichever table gives it, and are named by it.

The modes route itself is a stand-in here (it records the Protocol it is given); what it does with the protocol is
tested in tests/test_timescales_modes.py.
"""

import pytest

from lfo.app.sweep.file import SweepFileError, sweep_from_dict
from lfo.app.sweep.tasks import run_task
from lfo.app.timescales import MODES_PROTOCOL, Protocol, RouteTimes


def _modes_task(routes: dict):
    return next(t for t in sweep_from_dict({"routes": routes}).tasks() if t.route == "mode-timescales")


def test_the_modes_task_runs_the_protocol_of_the_timescales_route(tmp_path, monkeypatch):
    import lfo.app.timescales as timescales

    given = []

    def stand_in(scene, protocol):
        given.append(protocol)
        return RouteTimes("modes", times={"tau_osc": 0.02}, named={"tau_osc_s": 0.017})

    monkeypatch.setattr(timescales, "mode_times", stand_in)
    sweep = sweep_from_dict({"routes": {"timescales": {"seeds": [1], "hold": 0.5, "step": 0.2, "off_hold": 0.3,
                                                       "start": 2.0, "repeats": 2},
                                        "mode-timescales": {}}})
    particles = next(t for t in sweep.tasks() if t.route == "timescales")
    modes = next(t for t in sweep.tasks() if t.route == "mode-timescales")
    assert modes.options == {"step": 0.2, "hold": 0.5, "off_hold": 0.3}
    row = run_task(modes, tmp_path)
    assert row["status"] == "ok" and row["tau_osc_s"] == 0.02 and row["named_tau_osc_s"] == 0.017
    assert given == [Protocol(step=0.2, hold=0.5, off_hold=0.3)]
    for key in MODES_PROTOCOL:                      # the same values the particles' tasks run
        assert getattr(given[0], key) == particles.options[key]


def test_the_protocol_may_be_given_in_either_table_but_not_twice_differently():
    assert _modes_task({"mode-timescales": {"hold": 2}}).options["hold"] == 2.0
    both = sweep_from_dict({"routes": {"timescales": {"hold": 2.0}, "mode-timescales": {"off_hold": 0.2}}})
    assert {t.route: (t.options["hold"], t.options["off_hold"]) for t in both.tasks()} == {
        "timescales": (2.0, 0.2), "mode-timescales": (2.0, 0.2)}
    assert _modes_task({"timescales": {"hold": 2.0}, "mode-timescales": {"hold": 2}}).options["hold"] == 2.0
    with pytest.raises(SweepFileError) as err:
        sweep_from_dict({"routes": {"timescales": {"hold": 2.0}, "mode-timescales": {"hold": 0.5}}})
    message = str(err.value)
    assert "\n" not in message and "routes.timescales.hold = 2.0" in message
    assert "routes.mode-timescales.hold = 0.5" in message and "one protocol" in message
    with pytest.raises(SweepFileError, match=r"routes.mode-timescales.seeds is not an option"):
        sweep_from_dict({"routes": {"mode-timescales": {"seeds": [1]}}})


def test_a_modes_task_is_named_by_the_protocol_its_predictions_depend_on():
    default = _modes_task({"mode-timescales": {}}).name
    # start, cycles and recovery shape only the particles' runs: the same modes task, the same stored row
    assert _modes_task({"timescales": {"start": 3.0, "repeats": 8, "off_recover": 1.0},
                        "mode-timescales": {}}).name == default
    assert _modes_task({"timescales": {"hold": 1.0}, "mode-timescales": {}}).name == default    # the default hold
    names = {default} | {_modes_task({"mode-timescales": {key: value}}).name
                         for key, value in (("hold", 0.5), ("step", 0.2), ("off_hold", 0.3))}
    assert len(names) == 4                           # another protocol: another task, never a stored row reused
    assert _modes_task({"mode-timescales": {"hold": 2}}).name == _modes_task({"timescales": {"hold": 2.0},
                                                                             "mode-timescales": {}}).name


def test_the_sweep_files_protocol_defaults_are_those_of_the_protocol():
    """The sweep names a modes task by the options that differ from PROTOCOL's defaults: they must be the ones
    Protocol() runs."""
    import dataclasses

    from lfo.app.sweep.file import PROTOCOL
    from lfo.app.timescales import MODES_PROTOCOL, Protocol

    defaults = {f.name: f.default for f in dataclasses.fields(Protocol) if f.name != "seeds"}
    assert PROTOCOL == defaults
    assert set(MODES_PROTOCOL) <= set(PROTOCOL)
