"""Batch sizes that change with the infill budget used (the driver's option ``batch_schedule``).

A schedule is a list of pairs ``[fraction, size]``: once ``fraction`` of the infill budget
(``max_evaluations`` less the initial design) is used, the batches have ``size`` points;
before the first fraction, ``batch_size``. A batch of one refits the kriging after every
point (as egobox does), a batch of several evaluates its points at once (in parallel under
MPI) but chooses them on one fit. The size depends only on the samples so far, so a restarted
run replays the same batches.
"""

from omffd._messages import plain

__all__ = ["check_batch_schedule", "scheduled_batch_size"]


def check_batch_schedule(name, value):
    """Raise unless `value` is None or a valid schedule (pairs, fractions increasing).

    Parameters
    ----------
    name : str
        The option's name, for the message.
    value : list or None
        ``[[fraction, size], ...]``: fractions in [0, 1], strictly increasing; sizes
        integers >= 1.

    Raises
    ------
    ValueError
        Naming the option and the entry at fault.

    Examples
    --------
    >>> check_batch_schedule("batch_schedule", [[0.0, 1], [0.25, 4]])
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
        if not isinstance(entry, (list, tuple)) or len(entry) != 2:
            raise ValueError(f"Option `{name}`: entry {i} must be a pair [fraction, size], "
                             f"got {plain(entry)}.")
        frac, size = entry
        if isinstance(frac, bool) or not isinstance(frac, (int, float)) or not 0 <= frac <= 1:
            raise ValueError(f"Option `{name}`: entry {i} has fraction {plain(frac)}, not a "
                             "number in [0, 1].")
        if frac <= last:
            raise ValueError(f"Option `{name}`: entry {i} has fraction {plain(frac)}, not "
                             f"above the {plain(last)} before it.")
        if isinstance(size, bool) or not isinstance(size, int) or size < 1:
            raise ValueError(f"Option `{name}`: entry {i} has size {plain(size)}, not an "
                             "integer >= 1.")
        last = frac


def scheduled_batch_size(schedule, batch_size, n_used, n_budget):
    """Return the size of the next batch.

    Parameters
    ----------
    schedule : list of [float, int] or None
        The schedule (see :func:`check_batch_schedule`); None: `batch_size`.
    batch_size : int
        The size before the schedule's first fraction.
    n_used, n_budget : int
        Infill evaluations used so far and the infill budget.

    Returns
    -------
    int
        The size of the last entry whose fraction of `n_budget` is reached by `n_used`.

    Examples
    --------
    >>> sched = [[0.0, 1], [0.25, 4]]
    >>> [scheduled_batch_size(sched, 4, n, 80) for n in (0, 19, 20, 60)]
    [1, 1, 4, 4]
    >>> scheduled_batch_size([[0.5, 1]], 4, 39, 80), scheduled_batch_size([[0.5, 1]], 4, 40, 80)
    (4, 1)
    """
    size = batch_size
    for frac, n in schedule or ():
        if n_used >= frac * max(n_budget, 1):
            size = int(n)
    return size
