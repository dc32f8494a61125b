"""A SIGTERM or Ctrl-C whose exception lands in a finalizer (where Python drops it) still reaches the command."""

import gc
import signal
import sys
import time

import pytest

from lfo.app.interrupts import Terminated, interrupts_reach_the_command


class _RaisesInFinalizer:
    """Stands for a signal handled while Python runs a finalizer: its exception is dropped there."""

    def __init__(self, exc):
        self.exc = exc

    def __del__(self):
        raise self.exc


def _drop_in_finalizer(exc):
    _RaisesInFinalizer(exc)
    gc.collect()


@pytest.fixture
def python_handles_sigint():
    """Python's own SIGINT handler, as in the ``lfo`` process: a dropped KeyboardInterrupt comes from it. A test
    process may have SIGINT ignored (a pytest-xdist worker, or a test before this one), and then
    _thread.interrupt_main(SIGINT) does nothing, as the signal itself would."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


@pytest.mark.parametrize("exc, kind", [(Terminated(), Terminated), (KeyboardInterrupt(), KeyboardInterrupt)])
def test_a_signal_dropped_by_a_finalizer_is_delivered_again(exc, kind, python_handles_sigint):
    with pytest.raises(kind):
        with interrupts_reach_the_command():
            _drop_in_finalizer(exc)
            deadline = time.monotonic() + 5.0
            while time.monotonic() < deadline:     # the run going on after the finalizer
                time.sleep(0.001)


def test_the_handler_and_hook_are_restored():
    before_handler, before_hook = signal.getsignal(signal.SIGTERM), sys.unraisablehook
    with interrupts_reach_the_command():
        assert signal.getsignal(signal.SIGTERM) is not before_handler
    assert signal.getsignal(signal.SIGTERM) is before_handler and sys.unraisablehook is before_hook
