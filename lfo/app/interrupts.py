"""Ctrl-C and SIGTERM as exceptions that reach the command, also when they land in a finalizer.

Python runs a signal's handler in the main thread at its next bytecode check, wherever that is. When
that is inside a finalizer (a ``__del__``, a weakref callback such as a ``WeakValueDictionary``'s entry
removal), the exception the handler raises is printed as "Exception ignored in ..." and dropped: the
run would go on as if the signal had never come. :func:`interrupts_reach_the_command` installs a
``sys.unraisablehook`` that, for a dropped :class:`KeyboardInterrupt` (Ctrl-C) or :class:`Terminated`
(SIGTERM), delivers the same signal again :data:`REDELIVERY_DELAY` s later from a helper thread, by
when the main thread has left the finalizer; other unraisable exceptions go to the previous hook.
The helper thread trips the signal with :func:`_thread.interrupt_main`, which runs the Python handler
in the main thread without an operating-system signal, so a signal mask that a library set on the
main thread (and the helper thread inherits) cannot swallow the second delivery.
"""

from __future__ import annotations

import _thread
import contextlib
import signal
import sys
import threading

#: Delay (s) before a signal whose exception a finalizer dropped is delivered again.
REDELIVERY_DELAY = 0.01


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where Ctrl-C would be, so that a run saves and says how to continue."""


def _terminate(signum, frame):
    raise Terminated()


def _redeliver(signum: int) -> None:
    timer = threading.Timer(REDELIVERY_DELAY, _thread.interrupt_main, (signum,))
    timer.daemon = True
    timer.start()


@contextlib.contextmanager
def interrupts_reach_the_command():
    """SIGTERM raises :class:`Terminated`; a Ctrl-C or SIGTERM dropped by a finalizer comes again
    (module docstring). Only in the main thread, where Python handles signals; elsewhere nothing."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous_handler = signal.signal(signal.SIGTERM, _terminate)
    previous_hook = sys.unraisablehook

    def hook(unraisable):
        if isinstance(unraisable.exc_value, Terminated):
            _redeliver(signal.SIGTERM)
        elif isinstance(unraisable.exc_value, KeyboardInterrupt):
            _redeliver(signal.SIGINT)
        else:
            previous_hook(unraisable)

    sys.unraisablehook = hook
    try:
        yield
    finally:
        sys.unraisablehook = previous_hook
        signal.signal(signal.SIGTERM, previous_handler)
