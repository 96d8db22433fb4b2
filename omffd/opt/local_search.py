"""Bounded local minimization of a cheap vectorized criterion from several starts (SLSQP).

The infill searches of :class:`omffd.opt.surrogate_driver.SurrogateDriver` run a genetic
algorithm over kriging predictions; its members approach the bounds and the constraint
boundaries but rarely reach them. :func:`local_minimize` polishes a few of them with SciPy's
SLSQP in the unit cube of the design space: the bounds are met exactly and a constraint is
followed along its boundary. The criterion is vectorized over points (a kriging prediction
costs about as much for ``n_var + 1`` points as for one), so each gradient is a forward
difference computed in one call of the criterion -- or, where the caller has them (argument
``gradient``: the kriging's own derivatives), the exact derivatives at one point.
"""

import numpy as np
from scipy.optimize import minimize

from omffd._messages import plain

__all__ = ["local_minimize"]

#: Forward-difference step in the unit cube.
_STEP = 1e-7
#: Distance (unit cube) below which an end point is put on the bound it approaches.
_SNAP = 1e-10


def _to_design(u, lower, upper):
    """Map unit-cube points to the design space; 0 and 1 give the bounds exactly."""
    x = lower + u * (upper - lower)
    return np.where(u <= 0.0, lower, np.where(u >= 1.0, upper, x))


class _Memo:
    """Values and unit-cube gradients at the last point (forward differences or `gradient`)."""

    def __init__(self, func, lower, upper, gradient=None):
        self.func, self.lower, self.upper, self.gradient = func, lower, upper, gradient
        self.key = None
        self.n_calls = 0

    def at(self, u):
        key = u.tobytes()
        if key != self.key and self.gradient is not None:
            obj, g, dobj, dg = self.gradient(_to_design(u[None], self.lower, self.upper))
            span = self.upper - self.lower
            g = np.asarray(g, dtype=float).reshape(1, -1)
            dg = np.asarray(dg, dtype=float).reshape(1, g.shape[1], u.size)
            self.n_calls += 1
            self.value = (float(np.ravel(obj)[0]), g[0])
            self.grad = np.asarray(dobj, dtype=float).reshape(u.size) * span, dg[0].T * span[
                :, None]
            self.key = key
        if key != self.key:
            n = u.size
            sign = np.where(u + _STEP <= 1.0, 1.0, -1.0)
            pts = np.vstack([u, u + np.diag(sign * _STEP)])
            obj, g = self.func(_to_design(pts, self.lower, self.upper))
            obj = np.asarray(obj, dtype=float).reshape(n + 1)
            g = np.asarray(g, dtype=float).reshape(n + 1, -1)
            self.n_calls += 1
            h = (sign * _STEP)[:, None]
            self.value = (obj[0], g[0])
            self.grad = ((obj[1:] - obj[0])[:, None] / h)[:, 0], (g[1:] - g[0]) / h
            self.key = key
        return self


def local_minimize(func, x_starts, lower, upper, max_iter=40, tol=1e-9,
                   feasibility_tol=1e-8, gradient=None):
    """Minimize ``func`` subject to ``g <= 0`` and the bounds, from each start (SLSQP).

    Parameters
    ----------
    func : callable
        ``func(x) -> (obj, g)`` for ``x`` of shape (n, n_var): the criterion, shape (n,), and
        the constraints, shape (n, n_g) (feasible where ``<= 0``; ``n_g`` may be 0). Smooth
        where it matters; gradients are forward differences of step 1e-7 in the unit cube.
    x_starts : (k, n_var) array_like
        Starting points inside the bounds.
    lower, upper : (n_var,) array_like
        Bounds; every result lies inside them (bounds are reached exactly).
    max_iter : int
        SLSQP iterations per start.
    tol : float
        SLSQP tolerance (``ftol``).
    feasibility_tol : float
        Constraint violation accepted at an end point (SLSQP ends on an active constraint's
        boundary, on either side of it).
    gradient : callable, optional
        ``gradient(x) -> (obj, g, dobj, dg)``: ``func``'s values with their derivatives by
        ``x``, shapes (n,), (n, n_g), (n, n_var), (n, n_g, n_var); used at one point per
        call instead of ``func``'s forward differences (``func`` is then not called).

    Returns
    -------
    x : (k, n_var) ndarray
        The end point of each start (the start itself where SLSQP made it worse or left the
        feasible set by more than `feasibility_tol`).
    obj : (k,) ndarray
        ``func`` at `x`.
    g : (k, n_g) ndarray
        Constraints at `x`.
    n_calls : int
        Calls of ``func`` (each on ``n_var + 1`` points), or of ``gradient`` (one point).

    Examples
    --------
    >>> f = lambda x: (np.sum((x - 2.0) ** 2, axis=1), x[:, :1] + x[:, 1:] - 3.0)
    >>> x, obj, g, _ = local_minimize(f, [[0.0, 0.0]], [0.0, 0.0], [1.8, 1.8])
    >>> np.round(x, 6).tolist()  # on the constraint x0 + x1 = 3, bounds not active
    [[1.5, 1.5]]
    """
    lower = np.asarray(lower, dtype=float).reshape(-1)
    upper = np.asarray(upper, dtype=float).reshape(-1)
    if upper.shape != lower.shape or not np.all(np.isfinite(lower) & np.isfinite(upper)) \
            or np.any(upper <= lower):
        raise ValueError("`lower` and `upper` must be finite arrays of one length with "
                         f"lower < upper, got {plain(lower)} and {plain(upper)}.")
    span = upper - lower
    x_starts = np.asarray(x_starts, dtype=float)
    if x_starts.ndim == 1 and x_starts.size == lower.size:
        x_starts = x_starts[None]  # one start
    if x_starts.ndim != 2 or x_starts.shape[1] != lower.size:
        raise ValueError(f"`x_starts` must have shape (k, {lower.size}), got "
                         f"{x_starts.shape}.")
    if not np.all(np.isfinite(x_starts)):
        raise ValueError("`x_starts` must be finite.")
    if not isinstance(max_iter, (int, np.integer)) or max_iter < 1:
        raise ValueError(f"`max_iter` must be an integer >= 1, got {plain(max_iter)}.")
    memo = _Memo(func, lower, upper, gradient)
    xs, objs, gs = [], [], []
    for x0 in x_starts:
        u0 = np.clip((x0 - lower) / span, 0.0, 1.0)
        u = _slsqp(memo, u0, max_iter, tol)
        start = memo.at(u0).value
        end = memo.at(u).value
        ok = end[1].size == 0 or end[1].max() <= max(start[1].max(), 0.0) + feasibility_tol
        if not (ok and np.isfinite(end[0]) and end[0] <= start[0]):
            u, end = u0, start
        xs.append(_to_design(u, lower, upper))
        objs.append(end[0])
        gs.append(end[1])
    n_g = gs[0].size if gs else 0
    return (np.array(xs).reshape(-1, lower.size), np.array(objs, dtype=float),
            np.array(gs, dtype=float).reshape(len(gs), n_g), memo.n_calls)


def _slsqp(memo, u0, max_iter, tol):
    """Run SLSQP in the unit cube from `u0`; return its end point, clipped to the cube."""
    n_g = memo.at(u0).value[1].size
    cons = []
    if n_g:
        cons = [{"type": "ineq", "fun": lambda u: -memo.at(u).value[1],
                 "jac": lambda u: -memo.at(u).grad[1].T}]
    with np.errstate(all="ignore"):
        res = minimize(lambda u: memo.at(u).value[0], u0, jac=lambda u: memo.at(u).grad[0],
                       method="SLSQP", bounds=[(0.0, 1.0)] * u0.size, constraints=cons,
                       options={"maxiter": int(max_iter), "ftol": tol})
    if not np.all(np.isfinite(res.x)):
        return u0
    u = np.clip(res.x, 0.0, 1.0)
    return np.where(u < _SNAP, 0.0, np.where(u > 1.0 - _SNAP, 1.0, u))
