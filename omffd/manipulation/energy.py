"""Integration domains of the deformation energy (Eqs. (33), (34), (36), (38)-(40))."""

import numbers

import numpy as np
from scipy.spatial import cKDTree

from omffd._messages import plain
from omffd._properties import FixedOptions, read_only
from omffd.parallel.communicator import check_comm, collective, is_parallel
from omffd.parallel.statistics import global_max, global_median, global_size
from omffd.space import Space

__all__ = ["EnergyDomain"]

_KINDS = ("box", "points", "mesh_nodes", "distance")


class EnergyDomain(FixedOptions):
    """Where and with which weights the elastic energy is integrated.

    Build one with a class method:

    - :meth:`box` -- Gauss quadrature over the whole lattice (Eq. (34));
    - :meth:`points` -- given points with weights, e.g. an airfoil surface with arc-length
      weights (Eq. (33)) or mesh nodes with control volumes (Eqs. (36), (39));
    - :meth:`mesh_nodes` -- mesh nodes with control volumes and the variable stiffness
      ``E_i = E_0 (V_0 / V_i)^p`` (Eq. (38));
    - :meth:`distance` -- points with weights and ``E_i = E_0 (d_0 / d_i)^p`` by distance to
      the object (Eq. (40)).

    ``E_0`` is only a scale of the energy and does not change the solution.

    **Partitioned meshes (MPI).** The point kinds take a communicator ``comm``: each rank
    gives only its own integration points (its partition of the mesh nodes, every node on
    exactly one rank), the reference ``V_0`` or ``d_0`` is the median over all ranks, and a
    manipulation built on the domain sums the ranks' shares of the stiffness matrix
    (``MPI_Allreduce``; the matrix is ``(n dim)^2`` however large the mesh), so that every rank
    solves the same small KKT system and gets the serial result to round-off. The
    constructors and :meth:`integration` are then collective: every rank of ``comm`` calls
    them.

    Parameters
    ----------
    kind : {"box", "points", "mesh_nodes", "distance"}
        The kind (the class methods set it).
    points : (M, dim) array_like, optional
        Integration points (not for ``"box"``).
    weights : (M,) array_like, optional
        Their weights ``V_i E_i`` (default 1).
    order : int, optional
        Gauss points per direction per cell (``"box"`` only).
    comm : mpi4py.MPI.Intracomm, optional
        The ranks over which the points are spread (not for ``"box"``); None: serial.

    Examples
    --------
    >>> import omffd
    >>> lat = omffd.Lattice.box([0, 0], [1, 1], (4, 4))
    >>> params, weights = EnergyDomain.box().integration(lat)
    """

    def __init__(self, kind, points=None, weights=None, order=None, comm=None):
        if not isinstance(kind, str) or kind not in _KINDS:
            raise ValueError(f"kind must be one of {_KINDS}, got {plain(kind)}; build an "
                             "EnergyDomain with EnergyDomain.box(), .points(), .mesh_nodes() "
                             "or .distance()")
        if order is not None and (isinstance(order, (bool, np.bool_))
                                  or not isinstance(order, numbers.Integral)):
            raise TypeError(f"order must be an int >= 1 or None, got {plain(order)}")
        if order is not None and order < 1:
            raise ValueError(f"order must be >= 1, got {plain(order)}")
        comm = check_comm(comm)
        if kind == "box":
            if points is not None or weights is not None:
                raise ValueError("an EnergyDomain of kind 'box' takes no points or weights")
            if comm is not None:
                raise ValueError("comm applies to energies over points, not to kind 'box' "
                                 "(every rank integrates the whole lattice)")
            pts = w = None
        else:
            if order is not None:
                raise ValueError(f"order applies to kind 'box' only, not {plain(kind)}")
            if points is None:
                raise ValueError(f"an EnergyDomain of kind {plain(kind)} needs points")
            with collective(comm, f"EnergyDomain {plain(kind)}"):
                pts = _check_points(points)
                w = np.ones(pts.shape[0]) if weights is None else _check_weights(weights,
                                                                                 pts.shape[0])
            _check_same_dimension(pts, comm)
            pts.setflags(write=False)
            w.setflags(write=False)
        self._kind, self._points, self._weights, self._order = kind, pts, w, order
        self._comm = comm

    kind = read_only("_kind", 'The kind: ``"box"``, ``"points"``, ``"mesh_nodes"`` or '
                              '``"distance"``.')
    integration_points = read_only("_points", "The given integration points, (M, dim) "
                                              "(read-only), or None for the box.")
    integration_weights = read_only("_weights", "Their weights ``V_i E_i``, (M,) (read-only), "
                                                "or None for the box.")
    order = read_only("_order", "Gauss points per direction per cell of the box, or None.")
    comm = read_only("_comm", "The communicator over which the points are spread, or None "
                              "(serial).")

    @classmethod
    def box(cls, order=None):
        """Gauss quadrature over the lattice, ``order`` points per direction per cell (Eq. (34)).

        Parameters
        ----------
        order : int, optional
            Gauss points per direction per knot-span cell (default ``degree + 1``).

        Returns
        -------
        EnergyDomain
        """
        return cls("box", order=order)

    @classmethod
    def points(cls, points, weights=None, comm=None):
        """Integration points with weights (Eqs. (33), (36), (39) with uniform ``E``).

        Parameters
        ----------
        points : (M, dim) array_like
            Integration points (this rank's, with ``comm``); those outside the space are
            ignored.
        weights : (M,) array_like, optional
            Weights ``V_i E_i`` (default 1).
        comm : mpi4py.MPI.Intracomm, optional
            The ranks over which the points are spread.

        Returns
        -------
        EnergyDomain
        """
        return cls("points", points, weights, comm=comm)

    @classmethod
    def mesh_nodes(cls, points, volumes, p=1.0, v0=None, comm=None):
        """Mesh nodes with control volumes and ``E_i = (V_0 / V_i)^p`` (Eqs. (38), (39)).

        Parameters
        ----------
        points : (M, dim) array_like
            Mesh nodes (this rank's partition, with ``comm``).
        volumes : (M,) array_like
            Control volume (area in 2-D) of each node, positive.
        p : float
            Stiffness exponent: 0 uniform, > 0 small cells stiffer (about 1 is robust).
        v0 : float, optional
            Reference volume (default the median over all nodes, all ranks); only scales
            the energy.
        comm : mpi4py.MPI.Intracomm, optional
            The ranks over which the nodes are spread.

        Returns
        -------
        EnergyDomain
        """
        comm = check_comm(comm)
        with collective(comm, "EnergyDomain.mesh_nodes"):
            pts = _check_points(points)
            vol = _check_weights(volumes, pts.shape[0], name="volumes", positive=True)
            p = _check_real(p, "p")
            if v0 is not None:
                v0 = _check_real(v0, "v0")
                if not v0 > 0:
                    raise ValueError(f"v0 must be positive, got {plain(v0)}")
        if v0 is None:
            if global_size(pts.shape[0], comm) == 0:  # the same on every rank
                raise ValueError("EnergyDomain.mesh_nodes needs at least one node")
            v0 = global_median(vol, comm)
        return cls("mesh_nodes", pts, vol * (v0 / vol) ** p, comm=comm)

    @classmethod
    def distance(cls, points, weights, object_points, p=1.0, d0=None, comm=None):
        """Points with weights and ``E_i = (d_0 / d_i)^p`` by distance to an object (Eq. (40)).

        Parameters
        ----------
        points : (M, dim) array_like
            Integration points (e.g. uniformly distributed in the lattice; this rank's, with
            ``comm``).
        weights : (M,) array_like
            Volume weights.
        object_points : (K, dim) array_like
            Points sampling the object surface (all of them, on every rank); ``d_i`` is the
            distance to the nearest one, floored at 1e-3 of the largest distance so that
            ``E_i`` stays finite.
        p : float
            Stiffness exponent.
        d0 : float, optional
            Reference distance (default the median over all points, all ranks); only scales
            the energy.
        comm : mpi4py.MPI.Intracomm, optional
            The ranks over which the points are spread.

        Returns
        -------
        EnergyDomain
        """
        comm = check_comm(comm)
        with collective(comm, "EnergyDomain.distance"):
            pts = _check_points(points)
            w = _check_weights(weights, pts.shape[0])
            obj = _check_points(object_points, name="object_points")
            if obj.shape[1] != pts.shape[1]:
                raise ValueError("object_points must have the same dimension as points")
            p = _check_real(p, "p")
            if d0 is not None:
                d0 = _check_real(d0, "d0")
                if not d0 > 0:
                    raise ValueError(f"d0 must be positive, got {plain(d0)}")
            d = cKDTree(obj).query(pts)[0] if pts.shape[0] else np.zeros(0)
        if global_size(pts.shape[0], comm) == 0:  # the same on every rank
            raise ValueError("EnergyDomain.distance needs at least one point")
        d = np.maximum(d, 1e-3 * max(global_max(d, comm), np.finfo(float).tiny))
        d0 = global_median(d, comm) if d0 is None else d0
        return cls("distance", pts, w * (d0 / d) ** p, comm=comm)

    def integration(self, space):
        """Integration points and weights of the energy inside ``space``.

        Parameters
        ----------
        space : Space
            The deformation space (:class:`omffd.Lattice` or :class:`omffd.RBFSpace`).

        Returns
        -------
        params : (M, dim) ndarray
            The points in the space's coordinates (:meth:`omffd.space.Space.locate`); with
            a communicator, this rank's points only (possibly none).
        weights : (M,) ndarray
            Their weights; points outside the space are left out.
        """
        if not isinstance(space, Space):
            raise TypeError(f"space must be an omffd Space (Lattice or RBFSpace), got "
                            f"{type(space).__name__}")
        if self._kind == "box":
            return space.quadrature(self._order)
        if self._points.shape[1] != space.dim:  # the same on every rank (checked)
            raise ValueError(
                f"energy points have dimension {self._points.shape[1]}, the space {space.dim}"
            )
        with collective(self._comm, "locating the energy integration points"):
            _, params, inside = space.locate(self._points, outside="fixed")
        if global_size(np.count_nonzero(inside), self._comm) == 0:
            raise ValueError("no energy integration point lies inside the space")
        return params[inside], self._weights[inside]

    def __repr__(self):
        """Return a short description."""
        n = "" if self._points is None else f", {self._points.shape[0]} points"
        if is_parallel(self._comm):
            n += f" on rank {self._comm.Get_rank()} of {self._comm.Get_size()}"
        return f"EnergyDomain({self._kind!r}{n})"


def _check_real(value, name):
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {plain(value)}")
    if not np.isfinite(value):
        raise ValueError(f"{name} must be finite, got {plain(value)}")
    return float(value)


def _check_same_dimension(pts, comm):
    """Raise on every rank if the ranks' points do not all have the same dimension."""
    if not is_parallel(comm):
        return
    dims = comm.allgather(pts.shape[1])
    if len(set(dims)) > 1:
        raise ValueError(f"points must have the same dimension on every rank, got {dims} "
                         "(by rank)")


def _check_points(points, name="points"):
    try:
        pts = np.array(points, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a numeric (M, 2) or (M, 3) array, got "
                        f"{type(points).__name__}") from None
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        raise ValueError(f"{name} must have shape (M, 2) or (M, 3), got {np.shape(points)}")
    if not np.all(np.isfinite(pts)):
        raise ValueError(f"{name} must be finite")
    return pts


def _check_weights(weights, m, name="weights", positive=False):
    try:
        w = np.array(weights, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be {m} numbers, got {type(weights).__name__}") from None
    if w.shape != (m,):
        raise ValueError(f"{name} must have shape ({m},), got {w.shape}")
    if not np.all(np.isfinite(w)) or np.any(w < 0) or (positive and np.any(w == 0)):
        kind = "positive" if positive else "non-negative"
        raise ValueError(f"{name} must be finite and {kind}")
    return w
