"""Two-thread loops over independent pieces of work (internal)."""

import os
import threading
from concurrent.futures import ThreadPoolExecutor

from threadpoolctl import ThreadpoolController

__all__ = ["parallel", "workers"]

_STATE = {"controller": None, "pool": None}
_LOCK = threading.Lock()


def workers():
    """Return the number of threads :func:`parallel` uses (2, or 1 on one core)."""
    return min(2, os.cpu_count() or 1)


def _pool():
    with _LOCK:
        if _STATE["pool"] is None:
            _STATE["pool"] = ThreadPoolExecutor(max_workers=workers(),
                                                thread_name_prefix="omffd")
        return _STATE["pool"]


def parallel(func, items, blas=True):
    """Run ``func`` over ``items`` on two threads (NumPy releases the GIL in its loops).

    The threads are kept between calls (creating them costs more than a small product).
    With ``blas`` BLAS is held to one thread meanwhile: two threads each running a
    multi-threaded BLAS oversubscribe the cores, which made the products several times
    slower here. A call from inside a worker thread runs serially (no nested pools).

    Parameters
    ----------
    func : callable
        Called once per item; its return value is ignored.
    items : iterable
        Independent pieces of work.
    blas : bool
        Whether ``func`` calls BLAS (then it is limited to one thread while this runs).
    """
    items = list(items)
    if len(items) < 2 or workers() < 2 or threading.current_thread().name.startswith("omffd"):
        for it in items:
            func(it)
        return
    if not blas:
        for _ in _pool().map(func, items):
            pass
        return
    if _STATE["controller"] is None:
        _STATE["controller"] = ThreadpoolController()
    with _STATE["controller"].limit(limits=1, user_api="blas"):
        for _ in _pool().map(func, items):
            pass
