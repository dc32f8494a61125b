"""Errors a user can cause.

Every error that a bad input can provoke (a scene value out of range, an unreadable run
file, a signal too short to analyse, a continuum solve that diverges, an inelastic
collapse) is a :class:`UserError`. Its message is one line that names the offending value
and what is allowed. The ``lfo`` command prints it as ``error: <message>`` on stderr and
exits with code 2, without a traceback.
"""


class UserError(Exception):
    """Base class of every error caused by the user's input (CLI exit code 2)."""


class SceneError(UserError):
    """A scene value or scene file that is not allowed."""


class RunFileError(UserError):
    """A run file that cannot be read, is corrupted, or has another schema."""


class AnalysisError(UserError):
    """A signal that the LFO analysis cannot use (too short, NaN, bad sample rate)."""


class SolverError(UserError):
    """A continuum solve that fails (no steady state, divergence)."""


class CollapseError(UserError):
    """Inelastic collapse detected in the event-driven engine."""
