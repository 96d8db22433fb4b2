"""Contiguous blocks of a point array, one per rank (for tests, examples and benchmarks).

A CFD solver hands each rank its own partition of the mesh; when a script holds the whole
array (a test comparing with the serial result, a benchmark), :func:`block_slice` gives every
rank a contiguous block of nearly equal size, in rank order, so that the blocks concatenated
rank by rank are the whole array again.
"""

__all__ = ["block_slice"]


def block_slice(n, comm=None, rank=None, size=None):
    """Return this rank's block ``slice(start, stop)`` of ``n`` items.

    The first ``n % size`` ranks get one item more; ranks beyond ``n`` get an empty block.

    Parameters
    ----------
    n : int
        Number of items (>= 0).
    comm : mpi4py.MPI.Intracomm, optional
        The communicator (gives ``rank`` and ``size``).
    rank, size : int, optional
        Rank and number of ranks, instead of ``comm`` (default 0 and 1).

    Returns
    -------
    slice

    Examples
    --------
    >>> [block_slice(10, rank=r, size=3) for r in range(3)]
    [slice(0, 4, None), slice(4, 7, None), slice(7, 10, None)]
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 0:
        raise ValueError(f"n must be an int >= 0, got {n!r}")
    if comm is not None:
        if rank is not None or size is not None:
            raise ValueError("give either comm or rank and size, not both")
        rank, size = comm.Get_rank(), comm.Get_size()
    rank = 0 if rank is None else rank
    size = 1 if size is None else size
    if not (isinstance(size, int) and size >= 1 and isinstance(rank, int) and 0 <= rank < size):
        raise ValueError(f"rank must be in 0..size-1 and size >= 1, got rank {rank!r}, size "
                         f"{size!r}")
    base, extra = divmod(n, size)
    start = rank * base + min(rank, extra)
    return slice(start, start + base + (rank < extra))
