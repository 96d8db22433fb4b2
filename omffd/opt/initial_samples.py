"""Where the samples of a surrogate run come from before its first infill cycle.

Three sources, read by the driver in the driver's scaled space and handed to its
:class:`~omffd.opt.surrogate_optimizer.SurrogateOptimizer`: ``prior_samples`` (already
evaluated, e.g. mapped from a coarser level of a hierarchical run; not counted in the budget),
the driver cases of earlier recorder files (``restart_from``; counted, never re-run), and the
user's ``initial_cases`` (else the optimizer draws a Latin hypercube).
"""

import logging
import os

import numpy as np

from omffd._messages import plain
from omffd.opt.sample_set import SampleSet

__all__ = ["add_prior_samples", "add_restart_samples", "initial_case_points", "latin_hypercube"]

_logger = logging.getLogger(__name__)


def add_prior_samples(samples, layout, prior, msginfo):
    """Append the ``prior_samples`` option's samples (unscaled) to `samples`, scaled.

    Parameters
    ----------
    samples : SampleSet
        The run's samples.
    layout : DriverLayout
        The driver's layout and scaling.
    prior : dict
        ``x`` (n, n_var), ``f`` (n,) or (n, n_obj), optional ``c`` (n, n_con) and ``success``
        (n,), all unscaled.
    msginfo : str
        Prefix of error messages.

    Examples
    --------
    >>> import openmdao.api as om
    >>> from omffd.opt.driver_layout import DriverLayout
    >>> prob = om.Problem(reports=False)
    >>> _ = prob.model.add_subsystem("c", om.ExecComp("f = x ** 2"), promotes=["*"])
    >>> prob.model.add_design_var("x", lower=0.0, upper=10.0, ref=10.0)
    >>> prob.model.add_objective("f", ref=2.0)
    >>> _ = prob.setup()
    >>> prob.final_setup()
    >>> samples = SampleSet(1, 0)
    >>> add_prior_samples(samples, DriverLayout(prob.driver), {"x": [[5.0]], "f": [4.0]}, "")
    >>> samples.x.tolist(), samples.f.tolist(), samples.source.tolist()  # scaled by the refs
    ([[0.5]], [[2.0]], ['prior'])
    """
    x = np.atleast_2d(np.asarray(prior["x"], dtype=float))
    n = x.shape[0]
    f = np.asarray(prior["f"], dtype=float)
    if f.size != n * layout.n_obj:
        raise ValueError(f"{msginfo}: `prior_samples['f']` must hold {layout.n_obj} value(s) "
                         f"for each of the {n} samples, got shape {f.shape}.")
    f = f.reshape(n, layout.n_obj)
    if x.shape != (n, layout.n_var):
        raise ValueError(f"{msginfo}: `prior_samples['x']` must have shape "
                         f"({n}, {layout.n_var}), got {x.shape}.")
    c = np.asarray(prior.get("c", np.zeros((n, 0))), dtype=float)
    if c.size != n * layout.n_con:
        raise ValueError(f"{msginfo}: `prior_samples['c']` must have shape "
                         f"({n}, {layout.n_con}), got {c.shape}.")
    c = c.reshape(n, layout.n_con)
    ok = np.asarray(prior.get("success", np.ones(n, bool)), dtype=bool).reshape(n)
    for i in range(n):
        samples.add(layout.to_scaled("design_var", x[i]), layout.to_scaled("objective", f[i]),
                    layout.to_scaled("constraint", c[i]), ok[i], "prior", -1)


def add_restart_samples(samples, layout, paths, own_paths, msginfo):
    """Append the driver cases of earlier recorder files to `samples`, scaled.

    Parameters
    ----------
    samples : SampleSet
        The run's samples.
    layout : DriverLayout
        The driver's layout and scaling.
    paths : str, os.PathLike or sequence of them
        The ``restart_from`` option.
    own_paths : sequence of str
        The files this run records into: OpenMDAO has already truncated them, so they cannot
        be restarted from.
    msginfo : str
        Prefix of error messages.

    Examples
    --------
    >>> import tempfile
    >>> import openmdao.api as om
    >>> from omffd.opt.driver_layout import DriverLayout
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = os.path.join(tmp, "doe.sql")
    ...     prob = om.Problem(reports=False)
    ...     _ = prob.model.add_subsystem("c", om.ExecComp("f = x ** 2"), promotes=["*"])
    ...     prob.model.add_design_var("x", lower=0.0, upper=10.0, ref=10.0)
    ...     prob.model.add_objective("f")
    ...     prob.driver = om.DOEDriver(om.ListGenerator([[("x", 2.0)], [("x", 4.0)]]))
    ...     prob.driver.add_recorder(om.SqliteRecorder(path))
    ...     _ = prob.setup()
    ...     _ = prob.run_driver()
    ...     prob.cleanup()
    ...     samples = SampleSet(1, 0)
    ...     add_restart_samples(samples, DriverLayout(prob.driver), path, [], "")
    >>> samples.x.tolist(), samples.f.tolist(), samples.source.tolist()
    ([[0.2], [0.4]], [[4.0], [16.0]], ['restart', 'restart'])
    """
    paths = [paths] if isinstance(paths, (str, os.PathLike)) else list(paths)
    own = {os.path.abspath(p) for p in own_paths if p}
    for path in paths:
        if os.path.abspath(os.fspath(path)) in own:
            raise ValueError(f"{msginfo}: `restart_from` file {plain(os.fspath(path))} is also a "
                             "recorder of this run, which has overwritten it; record the "
                             "restarted run into a new file.")
    cases = SampleSet.read_recorder(paths, list(layout.slices), layout.obj_names,
                                    layout.con_names, derivatives=True)
    for x, f, c, ok, df, dc in cases:  # the derivatives are recorded scaled
        c = np.full(layout.n_con, np.nan) if c is None else c
        dc = None if dc.shape != (layout.n_con, layout.n_var) else dc
        samples.add(layout.to_scaled("design_var", x), layout.to_scaled("objective", f),
                    layout.to_scaled("constraint", c), ok, "restart", -1, df=df, dc=dc)
    _logger.info("%s: read %d cases from %s", msginfo, len(cases), paths)


def initial_case_points(layout, cases, msginfo):
    """Return the ``initial_cases`` option (dicts of unscaled values) as scaled points.

    Parameters
    ----------
    layout : DriverLayout
        The driver's layout and scaling.
    cases : list of dict
        Design variable name to unscaled value, one dict per point.
    msginfo : str
        Prefix of error messages.

    Returns
    -------
    (n, n_var) ndarray
        The scaled points, in the order given.

    Examples
    --------
    >>> import openmdao.api as om
    >>> from omffd.opt.driver_layout import DriverLayout
    >>> prob = om.Problem(reports=False)
    >>> _ = prob.model.add_subsystem("c", om.ExecComp("f = sum(x**2)", x=np.zeros(2)),
    ...                              promotes=["*"])
    >>> prob.model.add_design_var("x", lower=0.0, upper=4.0, ref=4.0)
    >>> prob.model.add_objective("f")
    >>> _ = prob.setup()
    >>> prob.final_setup()
    >>> initial_case_points(DriverLayout(prob.driver), [{"x": [1.0, 2.0]}], "").tolist()
    [[0.25, 0.5]]
    """
    pts = []
    for case in cases:
        x = np.empty(layout.n_var)
        for name, sl in layout.slices.items():
            if name not in case:
                raise ValueError(f"{msginfo}: initial case lacks design variable '{name}'.")
            x[sl] = np.ravel(case[name])
        pts.append(layout.to_scaled("design_var", x))
    return np.array(pts).reshape(-1, layout.n_var)


def latin_hypercube(lower, upper, n, criterion="ese", seed=None, n_default=None):
    """Return an SMT Latin hypercube of `n` points in the box ``[lower, upper]``.

    Parameters
    ----------
    lower, upper : (n_var,) ndarray
        Bounds.
    n : int or None
        Number of points (0: none; None: `n_default`).
    criterion : str
        SMT's LHS criterion (the ``doe_criterion`` option).
    seed : int, optional
        Seed of the design.
    n_default : int, optional
        Number of points when `n` is None (e.g. the optimizer's 10 per variable).

    Returns
    -------
    (n, n_var) ndarray

    Examples
    --------
    >>> doe = latin_hypercube(np.zeros(2), np.ones(2), 5, seed=0)
    >>> doe.shape, bool(np.all((doe >= 0.0) & (doe <= 1.0)))
    ((5, 2), True)
    """
    n = n_default if n is None else n
    if not n:
        return np.zeros((0, np.size(lower)))
    from smt.sampling_methods import LHS

    return LHS(xlimits=np.c_[lower, upper], criterion=criterion, seed=seed)(n)
