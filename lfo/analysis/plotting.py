"""Figures written by the commands: matplotlib without a screen, and one way to save."""

from __future__ import annotations

from lfo.core.errors import UserError


def pyplot():
    """``matplotlib.pyplot`` on the non-interactive Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path, dpi: int = 120, close: bool = True) -> None:
    """Write ``fig`` to ``path`` (format from the suffix) and close it (unless ``close`` is False).

    An unwritable path is a user error: one line naming the path, exit code 2.
    """
    import matplotlib.pyplot as plt

    try:
        fig.savefig(path, dpi=dpi)
    except (OSError, ValueError) as exc:
        raise UserError(f"cannot write the figure {str(path)!r}: {getattr(exc, 'strerror', None) or exc}") from None
    finally:
        if close:
            plt.close(fig)
