"""omffd.parallel: MPI communicators, partitions and thread limits (the ``mpi`` extra).

- :func:`check_comm`, :func:`is_parallel`, :func:`allreduce_sum`, :func:`check_same`,
  :func:`collective` and :class:`CollectiveError` -- communicators, sums over ranks, data
  every rank must hold whole, and errors all ranks agree on;
- :func:`global_median`, :func:`global_max`, :func:`global_size` -- statistics of values
  spread over the ranks, exact;
- :func:`block_slice` -- a contiguous block of an array per rank;
- :func:`thread_limit` -- one thread per rank (omffd's loops and BLAS).

See :doc:`/mpi` for the distributed deformation (an :class:`omffd.EnergyDomain` with a
communicator, :class:`omffd.om.LatticeToMeshComp` with ``distributed=True``) and the parallel
sample evaluation of the surrogate driver. mpi4py is imported only when a communicator is
used.
"""

from omffd._lazy import lazy_namespace

__all__, __getattr__, __dir__ = lazy_namespace(__name__, {
    "CollectiveError": "omffd.parallel.communicator",
    "allreduce_sum": "omffd.parallel.communicator",
    "block_slice": "omffd.parallel.partition",
    "check_comm": "omffd.parallel.communicator",
    "check_same": "omffd.parallel.communicator",
    "collective": "omffd.parallel.communicator",
    "global_max": "omffd.parallel.statistics",
    "global_median": "omffd.parallel.statistics",
    "global_size": "omffd.parallel.statistics",
    "import_mpi": "omffd.parallel.communicator",
    "is_parallel": "omffd.parallel.communicator",
    "thread_limit": "omffd.parallel.threads",
})
