"""Contiguous blocks of a point array, one per rank (for tests, examples and benchmarks).

A CFD solver hands each rank its own partition of the mesh; when a script holds the whole
array (a test comparing with the serial result, a benchmark), :func:`block_slice` gives every
rank a contiguous block of nearly equal size, in rank order, so that the blocks concatenated
rank by rank are the whole array again.
"""

from omffd._validation import integer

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

    Raises
    ------
    TypeError
        If ``n``, ``rank`` or ``size`` is not an integer (Python or numpy).
    ValueError
        If one is out of range.

    Examples
    --------
    >>> [block_slice(10, rank=r, size=3) for r in range(3)]
    [slice(0, 4, None), slice(4, 7, None), slice(7, 10, None)]
    """
    n = integer(n, "n", lo=0)
    if comm is not None:
        if rank is not None or size is not None:
            raise ValueError("give either comm or rank and size, not both")
        rank, size = comm.Get_rank(), comm.Get_size()
    size = integer(1 if size is None else size, "size", lo=1)
    rank = integer(0 if rank is None else rank, "rank", lo=0, hi=size - 1)
    base, extra = divmod(n, size)
    start = rank * base + min(rank, extra)
    return slice(start, start + base + (rank < extra))
