"""Batch sizes that change with the infill budget used (the driver's option ``batch_schedule``).

A schedule is a list of pairs ``[fraction, size]`` or triples ``[fraction, size, first]``:
once ``fraction`` of the infill budget (``max_evaluations`` less the initial design) is
used, the batches have ``size`` points, and with ``first`` (``"mean"`` or ``"ei"``) their
first point is chosen by that criterion (the option ``first_point``); before the first
fraction, ``batch_size`` and ``first_point``. A batch of one refits the kriging after every
point (as egobox does), a batch of several evaluates its points at once (in parallel under
MPI) but chooses them on one fit. The size depends only on the samples so far, so a restarted
run replays the same batches.
"""

import math
from numbers import Integral, Real

from omffd._messages import plain

__all__ = ["check_batch_schedule", "fraction_reached", "scheduled_batch"]


def check_batch_schedule(name, value):
    """Raise unless `value` is None or a valid schedule (fractions increasing).

    Parameters
    ----------
    name : str
        The option's name, for the message.
    value : list or None
        ``[[fraction, size], ...]`` or ``[[fraction, size, first], ...]``: fractions in
        [0, 1], strictly increasing; sizes integers >= 1; ``first`` ``"mean"`` or ``"ei"``.

    Raises
    ------
    ValueError
        Naming the option and the entry at fault.

    Examples
    --------
    >>> check_batch_schedule("batch_schedule", [[0.0, 1, "ei"], [0.25, 4, "mean"], [0.5, 1]])
    >>> check_batch_schedule("batch_schedule", [[0.5, 4], [0.25, 1]])
    Traceback (most recent call last):
    ...
    ValueError: Option `batch_schedule`: entry 1 has fraction 0.25, not above the 0.5 before it.
    """
    if value is None:
        return
    if not isinstance(value, (list, tuple)):
        raise ValueError(f"Option `{name}` must be a list of [fraction, size] pairs, got "
                         f"{plain(value)}.")
    last = -1.0
    for i, entry in enumerate(value):
        if not isinstance(entry, (list, tuple)) or len(entry) not in (2, 3):
            raise ValueError(f"Option `{name}`: entry {i} must be [fraction, size] or "
                             f"[fraction, size, first], got {plain(entry)}.")
        frac, size = entry[:2]
        if len(entry) == 3 and entry[2] not in ("mean", "ei"):
            raise ValueError(f"Option `{name}`: entry {i} has first point {plain(entry[2])}, "
                             "not 'mean' or 'ei'.")
        if isinstance(frac, bool) or not isinstance(frac, Real) or not 0 <= frac <= 1:
            raise ValueError(f"Option `{name}`: entry {i} has fraction {plain(frac)}, not a "
                             "number in [0, 1].")
        if frac <= last:
            raise ValueError(f"Option `{name}`: entry {i} has fraction {plain(frac)}, not "
                             f"above the {plain(last)} before it.")
        if isinstance(size, bool) or not isinstance(size, Integral) or size < 1:
            raise ValueError(f"Option `{name}`: entry {i} has size {plain(size)}, not an "
                             "integer >= 1.")
        last = frac


def fraction_reached(n_used, fraction, n_budget):
    """Whether `n_used` evaluations reach `fraction` of `n_budget` (at least 1).

    The threshold is the whole number ``ceil(fraction * n_budget)``, so that rounding does not
    move it by one evaluation (``0.07 * 100`` is ``7.000000000000001`` in floating point).

    Parameters
    ----------
    n_used : int
        Infill evaluations used so far.
    fraction : float
        Fraction of the infill budget, in [0, 1].
    n_budget : int
        The infill budget (taken as at least 1).

    Returns
    -------
    bool
        Whether ``n_used >= ceil(fraction * n_budget)``.

    Examples
    --------
    >>> fraction_reached(7, 0.07, 100), fraction_reached(6, 0.07, 100)
    (True, False)
    >>> fraction_reached(10, 0.5, 19), fraction_reached(9, 0.5, 19)
    (True, False)
    """
    return n_used >= math.ceil(fraction * max(n_budget, 1) - 1e-9)


def scheduled_batch(schedule, batch_size, first_point, n_used, n_budget):
    """Return the size of the next batch and the criterion of its first point.

    Parameters
    ----------
    schedule : list or None
        The schedule (see :func:`check_batch_schedule`); None: `batch_size`, `first_point`.
    batch_size : int
        The size before the schedule's first fraction.
    first_point : {"mean", "ei"}
        The first point's criterion until an entry gives another.
    n_used, n_budget : int
        Infill evaluations used so far and the infill budget.

    Returns
    -------
    size : int
        The size of the last entry whose fraction of `n_budget` is reached by `n_used`.
    first : str
        The criterion of the last such entry that gives one, else `first_point`.

    Examples
    --------
    >>> sched = [[0.0, 1, "ei"], [0.25, 4, "mean"], [0.5, 1]]
    >>> [scheduled_batch(sched, 4, "mean", n, 80) for n in (0, 19, 20, 40)]
    [(1, 'ei'), (1, 'ei'), (4, 'mean'), (1, 'mean')]
    >>> scheduled_batch([[0.5, 1]], 4, "ei", 39, 80), scheduled_batch([[0.5, 1]], 4, "ei", 40, 80)
    ((4, 'ei'), (1, 'ei'))
    """
    size, first = batch_size, first_point
    for entry in schedule or ():
        if fraction_reached(n_used, entry[0], n_budget):
            size = int(entry[1])
            first = entry[2] if len(entry) == 3 else first
    return size, first
