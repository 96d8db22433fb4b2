"""What the scripts under ``mpiexec`` share: a partitioned test mesh and the JSON report."""

import json

import numpy as np


def report(comm, result):
    """Gather every rank's ``result`` dict; rank 0 prints ``{"ranks": [...], ...}`` as JSON."""
    every = comm.gather(result, root=0)
    if comm.Get_rank() == 0:
        print(json.dumps({"size": comm.Get_size(), "ranks": every}), flush=True)


def max_error(a, b):
    """Largest absolute difference, relative to the largest magnitude of ``b``."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"shapes differ: {a.shape} and {b.shape}")
    scale = max(float(np.abs(b).max(initial=0.0)), 1e-300)
    return float(np.abs(a - b).max(initial=0.0) / scale)


def error_message(func):
    """Call ``func``; return ``"<ExceptionType>: <message>"`` of what it raises, or None."""
    try:
        func()
    except Exception as err:  # noqa: BLE001 -- the test compares the message
        return f"{type(err).__name__}: {err}"
    return None
