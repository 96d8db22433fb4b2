"""Growing set of evaluated samples of a surrogate-based optimization.

:class:`SampleSet` holds the design points, the objective and constraint values and a success
flag of every sample, whatever its origin: evaluated by the driver, read back from a previous
OpenMDAO recorder file (restart), or mapped from a coarser parameterization (hierarchical
levels). It also reads the driver cases of SQLite recorder files.
"""

import os

import numpy as np

from omffd._messages import plain
from omffd.opt.dominance import compromise_index, pareto_indices

__all__ = ["SampleSet"]

#: Start of the recorded message of an evaluation interrupted by an exception other than
#: ``AnalysisError`` (e.g. ``KeyboardInterrupt``): the case holds no result, and a restart
#: evaluates the point again.
INTERRUPTED = "interrupted, no result"


class SampleSet:
    """Samples of ``n_var`` design variables, ``n_obj`` objectives and ``n_con`` constraints.

    Parameters
    ----------
    n_var : int
        Number of scalar design variables.
    n_con : int
        Number of scalar constraints.
    n_obj : int
        Number of objectives.

    Attributes
    ----------
    x : (n, n_var) ndarray
        Design points.
    f : (n, n_obj) ndarray
        Objectives, NaN for a failed sample.
    c : (n, n_con) ndarray
        Constraints, NaN for a failed sample.
    df : (n, n_obj, n_var) ndarray
        Derivatives of the objectives with respect to the design variables, NaN where a
        sample has none.
    dc : (n, n_con, n_var) ndarray
        Derivatives of the constraints, NaN where a sample has none.
    success, source, cycle : (n,) ndarray
        Success flag, origin and cycle of each sample (see :meth:`add`).

    Examples
    --------
    >>> s = SampleSet(2, 0)
    >>> s.add([0.0, 1.0], 3.0, [], True, "evaluated", 0)
    >>> len(s), s.f.tolist()
    (1, [[3.0]])
    >>> s.add([0.5, 0.5], 1.0, [], True, "evaluated", 1, df=[2.0, -1.0])
    >>> s.df[:, 0].tolist(), s.n_gradients
    ([[nan, nan], [2.0, -1.0]], 1)
    """

    def __init__(self, n_var, n_con, n_obj=1):
        if not isinstance(n_var, (int, np.integer)) or n_var < 1:
            raise ValueError(f"`n_var` must be an integer >= 1, got {plain(n_var)}.")
        if not isinstance(n_con, (int, np.integer)) or n_con < 0:
            raise ValueError(f"`n_con` must be an integer >= 0, got {plain(n_con)}.")
        if not isinstance(n_obj, (int, np.integer)) or n_obj < 1:
            raise ValueError(f"`n_obj` must be an integer >= 1, got {plain(n_obj)}.")
        self.n_var, self.n_con, self.n_obj = int(n_var), int(n_con), int(n_obj)
        self.x = np.zeros((0, self.n_var))
        self.f = np.zeros((0, self.n_obj))
        self.c = np.zeros((0, self.n_con))
        self.df = np.zeros((0, self.n_obj, self.n_var))
        self.dc = np.zeros((0, self.n_con, self.n_var))
        self.success = np.zeros(0, dtype=bool)
        self.source = np.zeros(0, dtype="<U9")
        self.cycle = np.zeros(0, dtype=int)

    def __len__(self):
        """Return the number of samples."""
        return self.x.shape[0]

    def rows(self, X, F, C=None, ok=None, df=None, dc=None):
        """Return the points and responses given for this set, checked, one tuple per point.

        Parameters
        ----------
        X, F, C : (k, n_var), (k,) or (k, n_obj), (k, n_con) array_like
            The points, objectives and constraints (`C` may be None without constraints).
        ok : (k,) array_like of bool, optional
            Success flags (default all True; :meth:`add` fails non-finite responses).
        df, dc : (k, n_obj, n_var), (k, n_con, n_var) array_like, optional
            Derivatives.

        Returns
        -------
        list of tuple
            ``(x, f, c, ok, df, dc)`` per point (``df``/``dc`` None where not given), all
            checked before the first is returned.
        """
        X = np.asarray(X, dtype=float).reshape(-1, self.n_var)
        k = X.shape[0]
        F = np.asarray(F, dtype=float)
        if F.size != k * self.n_obj:
            raise ValueError(f"`F` must hold {self.n_obj} value(s) for each of the {k} points, "
                             f"got shape {F.shape}.")
        C = np.zeros((k, 0)) if C is None and self.n_con == 0 else np.asarray(C, dtype=float)
        if C.size != k * self.n_con:
            raise ValueError(f"`C` must have shape ({k}, {self.n_con}), got {C.shape}.")
        ok = np.ones(k, bool) if ok is None else np.asarray(ok, dtype=bool).reshape(k)
        F, C = F.reshape(k, self.n_obj), C.reshape(k, self.n_con)
        grads = [None if g is None else np.asarray(g, dtype=float) for g in (df, dc)]
        if any(g is not None and g.shape[:1] != (k,) for g in grads):
            raise ValueError(f"`df` and `dc` must have one row per point ({k}).")
        return [(X[i], F[i], C[i], ok[i], *(None if g is None else g[i] for g in grads))
                for i in range(k)]

    def add(self, x, f, c, success, source, cycle, df=None, dc=None):
        """Append one sample; a sample with a non-finite response is marked failed.

        A failed sample keeps no derivatives; non-finite derivatives of a successful sample
        are kept as NaN (no gradient there), the sample stays successful.

        Parameters
        ----------
        x : (n_var,) array_like
            Design point.
        f : float or (n_obj,) array_like
            Objective(s) (NaN if the evaluation failed).
        c : (n_con,) array_like
            Constraint values.
        success : bool
            Whether the evaluation succeeded.
        source : str
            ``"evaluated"``, ``"restart"`` or ``"prior"``.
        cycle : int
            Cycle of the evaluation.
        df : (n_obj, n_var) array_like, optional
            Derivatives of the objective(s) with respect to `x` (default: none, NaN).
        dc : (n_con, n_var) array_like, optional
            Derivatives of the constraints with respect to `x` (default: none, NaN).
        """
        df = self._derivative(df, self.n_obj, "df")
        dc = self._derivative(dc, self.n_con, "dc")
        x = np.asarray(x, dtype=float).reshape(self.n_var)
        c = np.asarray(c, dtype=float).reshape(self.n_con)
        f = np.asarray(f, dtype=float).reshape(-1)
        f = f if f.size == self.n_obj else np.full(self.n_obj, np.nan)
        ok = bool(success) and bool(np.all(np.isfinite(f))) and bool(np.all(np.isfinite(c)))
        if not ok:
            f, c = np.full(self.n_obj, np.nan), np.full(self.n_con, np.nan)
            df, dc = np.full_like(df, np.nan), np.full_like(dc, np.nan)
        self.x = np.vstack([self.x, x])
        self.df = np.concatenate([self.df, df[None]])
        self.dc = np.concatenate([self.dc, dc[None]])
        self.f = np.vstack([self.f, f])
        self.c = np.vstack([self.c, c])
        self.success = np.r_[self.success, ok]
        self.source = np.append(self.source, np.array([source], dtype=self.source.dtype))
        self.cycle = np.r_[self.cycle, int(cycle)]

    def _derivative(self, d, n_resp, name):
        """Return derivatives `d` as an (n_resp, n_var) array, NaN where missing."""
        shape = (n_resp, self.n_var)
        if d is None:
            return np.full(shape, np.nan)
        d = np.asarray(d, dtype=float)
        if d.size != n_resp * self.n_var:
            raise ValueError(f"`{name}` must have shape {shape}, got {d.shape}.")
        d = d.reshape(shape).copy()
        d[~np.isfinite(d)] = np.nan
        return d

    def set_derivatives(self, i, df=None, dc=None):
        """Set the derivatives of sample `i` (e.g. computed after it was added).

        Parameters
        ----------
        i : int
            Sample index.
        df : (n_obj, n_var) array_like, optional
            Derivatives of the objective(s); None leaves them.
        dc : (n_con, n_var) array_like, optional
            Derivatives of the constraints; None leaves them.
        """
        if not -len(self) <= i < len(self):
            raise IndexError(f"`i` must index the {len(self)} samples, got {i}.")
        if not self.success[i]:
            raise ValueError(f"Sample {i} failed: it has no derivatives.")
        if df is not None:
            self.df[i] = self._derivative(df, self.n_obj, "df")
        if dc is not None:
            self.dc[i] = self._derivative(dc, self.n_con, "dc")

    @property
    def has_gradient(self):
        """(n,) ndarray of bool: samples with a finite derivative of any response."""
        full = np.concatenate([self.df, self.dc], axis=1)
        return np.any(np.isfinite(full), axis=(1, 2))

    @property
    def n_gradients(self):
        """Number of samples with derivatives (int)."""
        return int(np.sum(self.has_gradient))

    def violation(self, lower, upper):
        """Return the total constraint violation of each sample (inf if it failed).

        Parameters
        ----------
        lower, upper : (n_con,) array_like
            Feasible interval of each constraint.

        Returns
        -------
        (n,) ndarray
            Sum of the distances of the constraints outside their interval.
        """
        v = np.maximum(np.asarray(lower) - self.c, 0.0) + np.maximum(self.c - np.asarray(upper),
                                                                     0.0)
        v = v.sum(axis=1) if self.n_con else np.zeros(len(self))
        return np.where(self.success, v, np.inf)

    def feasible(self, lower, upper, tol):
        """Return which samples succeeded and violate the constraints by at most `tol`.

        Parameters
        ----------
        lower, upper : (n_con,) array_like
            Feasible interval of each constraint.
        tol : float
            Accepted total violation.

        Returns
        -------
        (n,) ndarray of bool
        """
        return self.violation(lower, upper) <= tol

    def pareto(self, lower, upper, tol):
        """Return the indices of the feasible non-dominated samples, by first objective.

        Parameters
        ----------
        lower, upper : (n_con,) array_like
            Feasible interval of each constraint.
        tol : float
            Accepted total violation.

        Returns
        -------
        (p,) ndarray of int
            For one objective, the best feasible sample (or none).
        """
        return pareto_indices(self.f, self.feasible(lower, upper, tol))

    def incumbent(self, lower, upper, tol):
        """Return the index of the best sample, or None if every sample failed.

        The best feasible objective for one objective, the compromise of the Pareto set for
        several (:func:`~omffd.opt.dominance.compromise_index`); without a feasible sample,
        the least violating one.

        Parameters
        ----------
        lower, upper : (n_con,) array_like
            Feasible interval of each constraint.
        tol : float
            Accepted total violation.

        Returns
        -------
        int or None
        """
        if not self.success.any():
            return None
        front = self.pareto(lower, upper, tol)
        if front.size:
            return int(front[compromise_index(self.f[front])])
        return int(np.argmin(self.violation(lower, upper)))

    def reference_point(self, lower, upper, tol):
        """Return a hypervolume reference point: the worst feasible value plus 10 % of range.

        Parameters
        ----------
        lower, upper : (n_con,) array_like
            Feasible interval of each constraint.
        tol : float
            Accepted total violation.

        Returns
        -------
        (n_obj,) ndarray
            Over the feasible samples, or the successful ones if none is feasible.
        """
        use = self.feasible(lower, upper, tol)
        use = use if use.any() else self.success
        f = self.f[use]
        return f.max(axis=0) + 0.1 * np.maximum(np.ptp(f, axis=0), 1e-12 * np.abs(f).max(0))

    def contains(self, x, tol):
        """Return whether each point of `x` is within `tol` (max-norm) of a sample.

        Parameters
        ----------
        x : (m, n_var) array_like
            Points to look up.
        tol : (n_var,) array_like or float
            Tolerance of each coordinate.

        Returns
        -------
        (m,) ndarray of bool
        """
        x = np.asarray(x, dtype=float).reshape(-1, self.n_var)
        if len(self) == 0:
            return np.zeros(x.shape[0], dtype=bool)
        diff = np.abs(x[:, None, :] - self.x[None, :, :]) <= np.asarray(tol)
        return np.any(np.all(diff, axis=2), axis=1)

    @staticmethod
    def read_recorder(paths, desvar_names, objective_names, constraint_names,
                      derivatives=False):
        """Read the driver cases of SQLite recorder files, unscaled.

        Parameters
        ----------
        paths : str or sequence of str
            Recorder files, read in order.
        desvar_names, objective_names, constraint_names : sequence of str
            Names (as the driver knows them) of the design variables, objectives and
            constraints, in the order of the flat vectors.
        derivatives : bool
            Also return the total derivatives recorded with each case (the driver's option
            ``gradients``).

        Returns
        -------
        list of tuple
            ``(x, f, c, success)`` for every driver case (except the interrupted ones, see
            ``INTERRUPTED``), unscaled (driver units), flat
            (``f`` holds NaN for a missing objective, ``c`` is None if the case lacks a
            constraint); with `derivatives`, ``(x, f, c, success, df, dc)``, the
            derivatives as recorded (in the driver's scaled space), ``(n_obj, n_var)`` and
            ``(n_con, n_var)``, NaN where the case has none.
        """
        from omffd._openmdao import om

        if isinstance(paths, (str, bytes, os.PathLike)):
            paths = [paths]
        out = []
        for path in paths:
            reader = om.CaseReader(str(path))
            for case in reader.get_cases("driver", recurse=False):
                if str(case.msg or "").startswith(INTERRUPTED):
                    continue
                dvs = case.get_design_vars(scaled=False)
                missing = [n for n in desvar_names if n not in dvs]
                if missing:
                    raise ValueError(f"`restart_from` file {plain(path)} has no design variable "
                                     f"{plain(missing[0])}; it was written by another problem.")
                x = np.concatenate([np.ravel(dvs[n]) for n in desvar_names])
                objs = case.get_objectives(scaled=False)
                f = np.array([np.ravel(objs[n])[0] if n in objs else np.nan
                              for n in objective_names])
                cons = case.get_constraints(scaled=False)
                c = [np.ravel(cons[n]) for n in constraint_names if n in cons]
                if len(c) != len(constraint_names):
                    c, success = None, False
                else:
                    c = np.concatenate(c) if c else np.zeros(0)
                    success = bool(case.success)
                if not derivatives:
                    out.append((x, f, c, success))
                    continue
                sizes = [np.size(dvs[n]) for n in desvar_names]
                out.append((x, f, c, success,
                            _recorded_derivatives(case, objective_names, desvar_names, sizes),
                            _recorded_derivatives(case, constraint_names, desvar_names, sizes)))
        return out


def _recorded_derivatives(case, of_names, wrt_names, wrt_sizes):
    """Rows of the derivatives of `of_names` recorded with `case`, NaN where missing."""
    derivs = case.derivatives or {}
    rows = []
    for of in of_names:
        blocks, size = [], None
        for wrt, n in zip(wrt_names, wrt_sizes):
            d = derivs.get((of, wrt))
            blocks.append(None if d is None else np.atleast_2d(np.asarray(d, dtype=float)))
            size = size if d is None else blocks[-1].shape[0]
        size = 1 if size is None else size
        rows.append(np.hstack([np.full((size, n), np.nan) if b is None else b
                               for b, n in zip(blocks, wrt_sizes)]))
    n_var = int(sum(wrt_sizes))
    return np.vstack(rows) if rows else np.zeros((0, n_var))
