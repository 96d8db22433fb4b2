"""Threads per process: one per MPI rank when the ranks share the cores.

omffd runs a few loops on two threads (:mod:`omffd._parallel`: the stiffness moments, the
blending products) and NumPy's BLAS may start its own. Ranks of an MPI job that share the
cores of a node should each run on one thread, or they oversubscribe the cores:
:func:`thread_limit` holds both down for the duration of a block.
"""

import contextlib
import numbers

from threadpoolctl import threadpool_limits

from omffd import _parallel
from omffd._messages import plain

__all__ = ["thread_limit"]


@contextlib.contextmanager
def thread_limit(n=1):
    """Hold omffd's loops and BLAS to ``n`` threads inside a ``with`` block.

    Parameters
    ----------
    n : int
        Threads per process (>= 1).

    Examples
    --------
    >>> import omffd._parallel
    >>> with thread_limit(1):
    ...     omffd._parallel.workers()
    1
    """
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 1:
        raise ValueError(f"n must be an int >= 1, got {plain(n)}")
    old = _parallel.set_limit(int(n))
    try:
        with threadpool_limits(limits=int(n), user_api="blas"):
            yield
    finally:
        _parallel.set_limit(old)
