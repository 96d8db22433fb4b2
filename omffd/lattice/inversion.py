"""Parametric coordinates of physical points: closed-form on a box, else vectorized Newton."""

import numbers
import weakref

import numpy as np

from omffd._messages import plain
from omffd._parallel import parallel
from omffd.lattice._seeds import lattice_seeds
from omffd.lattice.cell_newton import cell_newton
from omffd.lattice.evaluation import small_inverse
from omffd.space import check_points

__all__ = ["RecentEmbeddings", "invert_map", "locate_points", "parametric_coordinates"]

_CHUNK = 262144
_START_CHUNK = 65536
_MAX_ITER = 40
_TOL = 1e-13
_QUADRATIC = 1e-7  # a step below this that falls quadratically is the last one needed
_INSIDE_TOL = 1e-12
_OUTSIDE = ("fixed", "error")


def _newton(lattice, points, start, lo=-0.5, hi=1.5):
    """Projected Newton iteration on x(U) = X within [lo, hi]; returns U and a converged flag.

    A point is converged when its step is below ``_TOL``, or when the step is so small and
    the convergence so clearly quadratic (the step falling like the square of the one
    before) that the next step would be below ``_TOL / 1000``: the step is taken and the
    iteration that would only confirm it is saved.
    """
    u = start.copy()
    conv = np.zeros(points.shape[0], dtype=bool)
    active = np.arange(points.shape[0])
    prev = np.full(points.shape[0], np.inf)
    for _ in range(_MAX_ITER):
        if active.size == 0:
            break
        ua = u[active]
        x, jac = lattice.map_and_jacobian(ua)
        resid = x - points[active]
        inv, _ = small_inverse(jac)
        step = np.einsum("nij,nj->ni", inv, resid)
        bad = ~np.all(np.isfinite(step), axis=1)
        step[bad] = 0.0
        big = np.abs(step).max(axis=1)
        scale = np.where(big > 0.25, 0.25 / np.maximum(big, 1e-300), 1.0)
        new = np.clip(ua - step * scale[:, None], lo, hi)
        u[active] = new
        with np.errstate(all="ignore"):
            next_step = big * (big / prev[active]) ** 2
        quadratic = (big <= _QUADRATIC) & np.isfinite(prev[active]) & (next_step <= 1e-3 * _TOL)
        done = ((big <= _TOL) | quadratic) & ~bad
        done &= np.all((new > lo) & (new < hi), axis=1) | (big <= _TOL)
        # held on the bound by a step that points out of it: no root inside, stop there
        stalled = (np.abs(new - ua).max(axis=1) <= _TOL) & ~done
        conv[active[done]] = True
        prev[active] = np.where(big > 0.25, np.inf, big)  # a limited step is no estimate
        active = active[~done & ~bad & ~stalled]
    return u, conv


def invert_map(lattice, points):
    """Find parametric coordinates ``U`` with ``x(U) = points`` for a curvilinear lattice.

    The start of each Newton iteration is the nearest sample (KD-tree; for many points, the
    sample nearest to the centre of the point's cell in a uniform grid) of a parametric grid
    with a few samples per knot span, moved by one Newton step with the Jacobian of that
    sample (kept with the samples: no evaluation of the map per point). The points are
    iterated cell by cell (:func:`~omffd.lattice.cell_newton.cell_newton`: one Newton step,
    then chord steps with its Jacobian); those whose iterate leaves the start's cell are
    iterated again from their start by Newton over the whole lattice, and points that do
    not converge are retried once from a finer grid. Steps are limited to 0.25 in parametric
    units and iterates are kept within [-0.5, 1.5], where the map is its polynomial
    extension. The extension may fold back over the lattice, so a point inside can also
    have a preimage outside [0, 1]: a point that converged outside is searched again within
    [0, 1], and its inside preimage is kept if there is one.

    Parameters
    ----------
    lattice : Lattice
        A lattice (its :meth:`~omffd.Lattice.map_and_jacobian` is used).
    points : (N, dim) ndarray
        Physical points.

    Returns
    -------
    params : (N, dim) ndarray
        Parametric coordinates (meaningful where ``converged``).
    converged : (N,) bool ndarray
        Whether Newton converged to 1e-13 in parametric space.

    Examples
    --------
    >>> import omffd
    >>> cp = omffd.Lattice.box([0, 0], [1, 1], (4, 4), degree=2).control_points.copy()
    >>> cp[1, 1] += 0.05  # a curvilinear lattice
    >>> lat = omffd.Lattice(cp, degree=2)
    >>> x = lat.map_and_jacobian(np.array([[0.3, 0.6]]))[0]
    >>> params, converged = invert_map(lat, x)
    >>> np.allclose(params, [[0.3, 0.6]]), converged.tolist()
    (True, [True])
    """
    npt = points.shape[0]
    params = np.empty((npt, lattice.dim))
    conv = np.zeros(npt, dtype=bool)
    coarse = None
    for per_span in (4, 16):
        todo = np.flatnonzero(~conv)
        if todo.size == 0:
            break
        seeds = lattice_seeds(lattice, per_span, todo.size)
        coarse = coarse or seeds
        pts = points if todo.size == npt else points[todo]
        start = np.empty_like(pts)

        def starts(s):  # the starts' temporaries chunk by chunk
            start[s : s + _START_CHUNK] = seeds.start(pts[s : s + _START_CHUNK])

        if seeds.grid is None:  # the KD-tree's queries take their own threads
            for s in range(0, todo.size, _START_CHUNK):
                starts(s)
        else:  # the grid's lookups, on two threads
            parallel(starts, range(0, todo.size, _START_CHUNK))
        u, c = cell_newton(lattice, pts, start)
        rest = np.flatnonzero(~c)  # left their start's cell: once more from their iterate
        if rest.size:
            again = np.clip(u[rest], -0.5, 1.5)
            u[rest], c[rest] = cell_newton(lattice, pts[rest], again)
            rest = rest[~c[rest]]  # then the general iteration
        for s in range(0, rest.size, _CHUNK):
            sel = rest[s : s + _CHUNK]
            u[sel], c[sel] = _newton(lattice, pts[sel], start[sel])
        if todo.size == npt:
            params, conv = u, c
        else:
            params[todo] = u
            conv[todo] = c
    # a point that converged outside [0, 1] may have a second preimage inside; only points
    # within the control net's bounding box can (the map is a convex combination there)
    lo, hi = lattice.bounds
    pad = 1e-12 * lattice.size
    out = np.flatnonzero(conv & ~_within(params, -_INSIDE_TOL, 1 + _INSIDE_TOL)
                         & _within(points, lo - pad, hi + pad))
    if out.size:
        for s in range(0, out.size, _CHUNK):
            sel = out[s : s + _CHUNK]
            start = np.clip(coarse.start(points[sel]), 0.0, 1.0)
            u, c = _newton(lattice, points[sel], start, 0.0, 1.0)
            params[sel[c]] = u[c]
    return params, conv


def parametric_coordinates(lattice, points):
    """Parametric coordinates ``U`` with ``x(U) = points``: closed-form, per axis or Newton.

    Closed-form if the map is affine, by 1-D Newton iterations per direction if it is
    separable (:class:`~omffd.lattice.separable.SeparableMap`), else :func:`invert_map`.

    Parameters
    ----------
    lattice : Lattice
        The lattice.
    points : (N, dim) ndarray
        Validated physical points.

    Returns
    -------
    params : (N, dim) ndarray
        Parametric coordinates (unclipped).
    converged : (N,) bool ndarray or None
        Newton's convergence flags (None for an affine map, where every point is exact).

    Examples
    --------
    >>> import omffd
    >>> lat = omffd.Lattice.box([0, 0], [2, 1], (4, 4), degree=2)
    >>> params, converged = parametric_coordinates(lat, np.array([[0.5, 0.5]]))
    >>> np.allclose(params, [[0.25, 0.5]]), converged is None  # closed-form on a box
    (True, True)
    """
    affine = lattice.affine_map
    if affine is None and lattice.separable_map is not None:  # a rectilinear net: per axis
        return lattice.separable_map.invert(points)
    if affine is None:
        return invert_map(lattice, points)
    a, c = affine
    if np.count_nonzero(a - np.diag(np.diag(a))) == 0:  # axis-aligned box
        params = points - c
        params *= 1.0 / np.diag(a)
    else:
        params = (points - c) @ np.linalg.inv(a).T
    return params, None


def locate_points(lattice, points, outside="fixed", tol=1e-12, recent=None):
    """Validate points and find their parametric coordinates in a lattice.

    The inversion of a curvilinear lattice is the costly part of full mode: if one of the
    ``recent`` embeddings holds exactly these points (the mesh nodes embedded, then given as
    the energy's integration points), its coordinates are reused instead of inverting again.

    Parameters
    ----------
    lattice : Lattice
        The lattice.
    points : (N, dim) array_like
        Points (copied, never modified).
    outside : {"fixed", "error"}
        Points outside the lattice: keep them in place, or raise a ValueError listing them.
    tol : float
        Parametric tolerance for a point to count as on the border (inside).
    recent : RecentEmbeddings, optional
        The lattice's last embeddings.

    Returns
    -------
    points : (N, dim) ndarray
        A validated copy of the points.
    params : (N, dim) ndarray
        Parametric coordinates, clipped onto [0, 1] only within ``tol``; NaN where the
        inversion did not converge.
    inside : (N,) bool ndarray

    Examples
    --------
    >>> import omffd
    >>> lat = omffd.Lattice.box([0, 0], [2, 1], (4, 4), degree=2)
    >>> points, params, inside = locate_points(lat, [[0.5, 0.5], [3.0, 0.5]])
    >>> inside.tolist(), np.allclose(params[0], [0.25, 0.5])
    ([True, False], True)
    """
    if not isinstance(outside, str) or outside not in _OUTSIDE:
        raise ValueError(f"outside must be one of {_OUTSIDE}, got {plain(outside)}")
    if isinstance(tol, (bool, np.bool_)) or not isinstance(tol, numbers.Real) or not (
            0 <= tol < 0.5):
        raise ValueError(f"tol must be a float in [0, 0.5), got {plain(tol)}")
    pts = check_points(points, lattice.dim)
    emb = None if recent is None else recent.find(pts, tol)
    if emb is not None:
        params, inside = emb.params.copy(), emb.inside.copy()
        _check_outside(outside, inside, pts.shape[0])
        return pts, params, inside
    params, converged = parametric_coordinates(lattice, pts)
    inside = _within(params, -tol, 1.0 + tol)
    if converged is not None:
        inside &= converged
    _check_outside(outside, inside, pts.shape[0])
    if np.all(inside):
        np.clip(params, 0.0, 1.0, out=params)
    else:
        np.clip(params, 0.0, 1.0, out=params, where=inside[:, None])
    if converged is not None:
        params[~converged] = np.nan
    return pts, params, inside


class RecentEmbeddings:
    """A lattice's last few live embeddings, weakly held, for reusing their inversions.

    Full mode embeds the mesh nodes and then gives the same nodes to the energy, whose
    locate would invert them again; :func:`locate_points` takes the parametric coordinates
    of a kept embedding of exactly the same points (compared by value) and ``tol`` instead.
    An embedding no longer referenced elsewhere is dropped. Pickled (or copied to another
    process) empty.

    Examples
    --------
    >>> recent = RecentEmbeddings()
    >>> recent.find(np.zeros((1, 2)), 1e-12) is None
    True
    """

    _KEEP = 4

    def __init__(self):
        self._refs = ()

    def add(self, embedding, tol):
        """Keep ``embedding``, dropping dead and the oldest ones.

        Parameters
        ----------
        embedding : Embedding
            An embedding of the lattice.
        tol : float
            The ``tol`` it was built with.
        """
        live = [r for r in self._refs if r[0]() is not None]
        self._refs = tuple(live[1 - self._KEEP :]) + ((weakref.ref(embedding), tol),)

    def find(self, points, tol):
        """Return a kept embedding of exactly ``points`` built with ``tol``, or None.

        Parameters
        ----------
        points : (N, dim) ndarray
            Validated points.
        tol : float
            The ``tol`` of the locate.

        Returns
        -------
        Embedding or None
        """
        for ref, used_tol in self._refs:
            emb = ref() if used_tol == tol else None
            if (emb is not None and emb.points.shape == points.shape
                    and np.array_equal(emb.points, points)):
                return emb
        return None

    def grouping(self, params):
        """Return the cell grouping of a kept embedding of exactly ``params``, or None.

        Parameters
        ----------
        params : (M, dim) ndarray
            Parametric coordinates of the inside points of an embedding, in point order.

        Returns
        -------
        tuple or None
            ``order, starts, first`` as :func:`omffd.lattice.cells.cell_groups` gives them
            for ``params`` and the undamped 1-D basis values of the sorted points,
            ``(p_d + 1, M)`` per direction (None for a damped lattice), or None.
        """
        for ref, _ in self._refs:
            emb = ref()
            if emb is None:
                continue
            rows, starts, first, factors = emb.cell_grouping
            if params.shape != (rows.size, emb.dim) or rows.size == 0:
                continue
            out = emb.n_outside != 0
            # the first sorted point, then all: a mismatch is mostly seen at once
            first_row = int(np.count_nonzero(emb.inside[: rows[0]])) if out else rows[0]
            if not (np.array_equal(params[first_row], emb.params[rows[0]]) and np.array_equal(
                    emb.params[emb.inside] if out else emb.params, params)):
                continue
            order = (np.cumsum(emb.inside) - 1)[rows] if out else rows
            return order, starts, first, (None if emb.space.damping is not None else factors)
        return None

    def __reduce__(self):
        """Pickle empty: weak references do not travel."""
        return (RecentEmbeddings, ())


def _within(a, lo, hi):
    """Rows of ``a`` (N, dim) within ``[lo, hi]`` (scalars or (dim,)), column by column."""
    lo, hi = np.broadcast_to(lo, a.shape[1:]), np.broadcast_to(hi, a.shape[1:])
    ok = np.ones(a.shape[0], dtype=bool)
    for d in range(a.shape[1]):  # ten times faster than reductions over rows of three
        ok &= a[:, d] >= lo[d]
        ok &= a[:, d] <= hi[d]
    return ok


def _check_outside(outside, inside, npt):
    if outside == "error" and not np.all(inside):
        bad = np.flatnonzero(~inside)
        raise ValueError(
            f"{bad.size} of {npt} points lie outside the lattice (outside='error'); "
            f"first indices: {bad[:10].tolist()}"
        )
