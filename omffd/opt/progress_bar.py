"""Progress bar of a surrogate-based optimization run (tqdm).

:class:`ProgressBar` shows the evaluations done out of the budget, the best feasible objective
so far (or the hypervolume of the front for several objectives), the elapsed time and tqdm's
estimate of the time left. By default it is shown only when the standard error stream is a
terminal, so that logs, pipes and test runs stay clean.
"""

import sys

from tqdm.auto import tqdm
from tqdm.contrib.logging import logging_redirect_tqdm

from omffd._messages import plain

__all__ = ["ProgressBar"]


class ProgressBar:
    """A tqdm bar over the evaluation budget.

    Parameters
    ----------
    total : int
        Evaluation budget.
    initial : int
        Evaluations already done (e.g. read back from a restart file).
    label : str
        Text in front of the bar, e.g. the level of a hierarchical run (``"coarse"``).
    mode : {True, False, "always"}
        ``True`` shows the bar when ``sys.stderr`` is a terminal, ``"always"`` also when it is
        not, ``False`` never.

    Examples
    --------
    >>> with ProgressBar(10, label="coarse", mode=False) as bar:
    ...     bar.update(1, "best CD=0.0285")
    >>> bar.n
    1
    """

    def __init__(self, total, initial=0, label="", mode=True):
        if mode not in (True, False, "always"):
            raise ValueError(f"`mode` must be True, False or 'always', got {plain(mode)}.")
        self.n = int(initial)
        stream = sys.stderr
        enabled = mode == "always" or (mode is True and _is_terminal(stream))
        self._bar = self._redirect = None
        if enabled:
            self._bar = tqdm(total=int(total), initial=int(initial), desc=label or None,
                             unit="eval", file=stream, dynamic_ncols=True, leave=True)

    @property
    def enabled(self):
        """Whether the bar is drawn (bool)."""
        return self._bar is not None

    def update(self, n=1, postfix=None):
        """Count `n` more evaluations and show `postfix` (e.g. the best value) after the bar.

        Parameters
        ----------
        n : int
            Number of evaluations done since the last update.
        postfix : str, optional
            Text after the bar.
        """
        self.n += int(n)
        if self._bar is not None:
            if postfix is not None:
                self._bar.set_postfix_str(postfix, refresh=False)
            self._bar.update(int(n))

    def close(self):
        """Close the bar (it stays on the screen)."""
        if self._redirect is not None:
            self._redirect.__exit__(None, None, None)
            self._redirect = None
        if self._bar is not None:
            self._bar.close()

    def __enter__(self):
        """Return the bar; log records go through tqdm while it is shown."""
        if self._bar is not None:
            self._redirect = logging_redirect_tqdm()
            self._redirect.__enter__()
        return self

    def __exit__(self, *exc):
        """Close the bar."""
        self.close()


def _is_terminal(stream):
    isatty = getattr(stream, "isatty", None)
    return bool(isatty is not None and isatty())
