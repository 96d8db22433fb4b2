"""Hierarchical coarse-to-fine surrogate-based optimization (Sec. V.B-C, Fig. 21, seed paper).

A level is an OpenMDAO problem driven by :class:`omffd.opt.surrogate_driver.SurrogateDriver`.
When a level stops, every one of its samples is mapped into the design space of the next,
finer parameterization -- which must contain the coarser one, so that the mapped design is the
same geometry -- and trains the finer models without being run again (the driver's
``prior_samples``). For pilot-point parameterizations the mapping is the enrichment of
Sec. IV.G: :func:`pilot_point_mapping` puts the new pilots where the coarse deformation puts
them. The significance of each variable (Sobol indices of the kriging mean) is reported per
level, and :func:`select_by_significance` uses it to choose where to refine next -- the
automatic adaptive parameterization the paper names as future work.

A finer level whose driver has ``gradients=True`` computes the total derivatives of the model
at every mapped sample (one model run and ``compute_totals`` each, counted as gradient
evaluations, not in the budget): the mapped samples all lie in the coarser subspace, and
these fine-space gradients tell the finer models how the responses change along the new
directions. Without gradients, ``new_direction_step`` starts each finer level with an axial
design around the best mapped sample along those directions
(:func:`~omffd.opt.new_direction_design.new_direction_design`), a few of its evaluations.
"""

import logging
import warnings

import numpy as np

from omffd._messages import plain
from omffd.opt.hierarchical_result import HierarchicalResult
from omffd.opt.new_direction_design import is_step, new_direction_design

__all__ = ["HierarchicalOptimization", "pilot_point_mapping", "select_by_significance"]

_logger = logging.getLogger(__name__)


def pilot_point_mapping(dm, new_pilots, free=None, free_fine=None, n_extra=0):
    """Return the mapping of coarse pilot displacements into an enriched pilot set.

    Parameters
    ----------
    dm : object
        The coarse direct-manipulation object; only ``dm.enrich(new_pilots, dX) -> (dm2, dX2)``
        is used (``dm2.solve(dX2)`` gives the same geometry as ``dm.solve(dX)``).
    new_pilots : (q_new, dim) array_like
        The pilot points added at the finer level.
    free : (q, dim) array_like of bool, optional
        Which coarse displacement components are design variables (the others are 0), in
        point-major order; default all.
    free_fine : (q + q_new, dim) array_like of bool, optional
        Which components of the enriched displacements are design variables of the finer
        level; default all.
    n_extra : int
        Number of trailing design variables that are not pilot displacements (e.g. an angle
        of attack), passed through unchanged.

    Returns
    -------
    callable
        ``mapping(x) -> x_fine`` for coarse designs ``x`` of shape (n, n_free + n_extra).

    Notes
    -----
    The enrichment is linear in ``dX`` (``dX2 = [dX; b_new T dX]``), so the mapping is built
    once as a matrix from one ``enrich`` call per coarse design variable, whatever the number
    of samples.

    Examples
    --------
    >>> class MeanEnrichment:  # a stand-in: the new pilot moves as the mean of the old ones
    ...     def enrich(self, new_pilots, dX):
    ...         return self, np.vstack([dX, dX.mean(axis=0, keepdims=True)])
    >>> mapping = pilot_point_mapping(MeanEnrichment(), [[0.5, 0.0]])
    >>> mapping([[1.0, 0.0, 3.0, 2.0]]).tolist()  # 2 pilots in 2-D -> 3 pilots
    [[1.0, 0.0, 3.0, 2.0, 2.0, 1.0]]
    """
    new_pilots = np.asarray(new_pilots, dtype=float)
    if new_pilots.ndim != 2:
        raise ValueError(f"`new_pilots` must be a 2-dimensional array, got {new_pilots.shape}.")
    if not callable(getattr(dm, "enrich", None)):
        raise TypeError("`dm` must have an `enrich(new_pilots, dX)` method.")
    dim = new_pilots.shape[1]

    mask = None if free is None else np.asarray(free, dtype=bool)
    cache = {}

    def linear_map(n_pilot_vars):
        """Matrix of the (linear) enrichment, from one ``enrich`` call per free component."""
        if n_pilot_vars in cache:
            return cache[n_pilot_vars]
        m = np.ones((n_pilot_vars // dim, dim), dtype=bool) if mask is None else mask
        if m.sum() != n_pilot_vars:
            raise ValueError(f"`free` selects {int(m.sum())} components but the designs have "
                             f"{n_pilot_vars} pilot variables.")
        cols = []
        for j in range(n_pilot_vars):
            e = np.zeros(n_pilot_vars)
            e[j] = 1.0
            dx = np.zeros(m.shape)
            dx[m] = e
            _, dx2 = dm.enrich(new_pilots, dx)
            dx2 = np.asarray(dx2, dtype=float)
            fine = (np.ones(dx2.shape, dtype=bool) if free_fine is None
                    else np.asarray(free_fine, dtype=bool))
            if fine.shape != dx2.shape:
                raise ValueError(f"`free_fine` must have shape {dx2.shape}, got {fine.shape}.")
            cols.append(dx2[fine])
        cache[n_pilot_vars] = np.array(cols).T
        return cache[n_pilot_vars]

    def mapping(x):
        x = np.atleast_2d(np.asarray(x, dtype=float))
        n_pilot_vars = x.shape[1] - n_extra
        if n_pilot_vars < 1 or n_pilot_vars % dim and mask is None:
            raise ValueError(f"The designs have {x.shape[1]} columns, not {n_extra} extra "
                             f"variables plus whole pilot displacements of dimension {dim}.")
        return np.hstack([x[:, :n_pilot_vars] @ linear_map(n_pilot_vars).T,
                          x[:, n_pilot_vars:]])

    return mapping


def select_by_significance(sobol, candidates, n_select):
    """Choose the refinement candidates attached to the most significant variables.

    Parameters
    ----------
    sobol : SobolIndices
        Significance of the variables of the current level.
    candidates : dict
        Candidate name to the indices of the current variables it refines (e.g. a new pilot
        point to the displacement variables of its neighbouring pilots).
    n_select : int
        Number of candidates to choose.

    Returns
    -------
    list
        The names of the chosen candidates, most significant first (score: the sum of the
        total Sobol indices of the attached variables).

    Examples
    --------
    >>> from omffd.opt.sobol import SobolIndices
    >>> sobol = SobolIndices(first=np.array([0.1, 0.6, 0.2]), total=np.array([0.1, 0.7, 0.2]),
    ...                      variance=1.0, names=("x0", "x1", "x2"))
    >>> select_by_significance(sobol, {"left": [0, 2], "right": [1]}, 1)
    ['right']
    """
    if not isinstance(n_select, (int, np.integer)) or not 0 < n_select <= len(candidates):
        raise ValueError(f"`n_select` must be an integer in [1, {len(candidates)}], "
                         f"got {plain(n_select)}.")
    total = np.asarray(sobol.total)
    scores = {}
    for name, idx in candidates.items():
        idx = np.atleast_1d(np.asarray(idx, dtype=int))
        if idx.size == 0 or idx.min() < 0 or idx.max() >= total.size:
            raise ValueError(f"`candidates[{plain(name)}]` must index the {total.size} variables.")
        scores[name] = float(total[idx].sum())
    order = sorted(scores, key=lambda k: -scores[k])
    return order[:n_select]


class HierarchicalOptimization:
    """Run surrogate-based optimizations from a coarse to finer parameterizations.

    Parameters
    ----------
    levels : sequence
        The first item is a callable returning the coarsest :class:`openmdao.api.Problem`
        (driven by a ``SurrogateDriver``; set up by ``build`` or not: a problem that is not
        set up yet is set up here). Each later item is either a tuple
        ``(build, mapping)`` -- ``build()`` returns the finer problem and ``mapping(x)`` maps
        the (n, n_var) unscaled designs of the previous level into it -- or a callable
        ``refine(previous_result) -> (build, mapping)`` that decides the next level from the
        previous one (adaptive mode, e.g. with :func:`select_by_significance`).

    new_direction_step : float, optional
        Start every finer level with an axial design along the directions its mapped samples
        do not span (:func:`~omffd.opt.new_direction_design.new_direction_design`), around the
        best mapped sample, at this fraction of each variable's range: the level's
        ``initial_cases`` (evaluated first, counted in its budget, replayed by a restart like
        any initial design). Default none: the level starts with its infill.
    new_direction_sides : {1, 2}
        Points per new direction of that design: both sides, or the side with more room.

    Notes
    -----
    With several objectives every sample of every objective is mapped; a level whose driver
    has no ``ref_point`` gets the first level's, so that the hypervolumes of the levels are
    measured against one reference point.

    Examples
    --------
    Minimize ``|x - 0.3|^2`` with one variable, then with two (the coarse design ``x``
    is the fine design ``(x, x)``):

    >>> import openmdao.api as om
    >>> from omffd.opt.analytic_comp import AnalyticComp
    >>> from omffd.opt.surrogate_driver import SurrogateDriver
    >>> def level(n_var):
    ...     def build():
    ...         prob = om.Problem(reports=False)
    ...         f = lambda x: np.sum((x - 0.3) ** 2, axis=1)
    ...         prob.model.add_subsystem("c", AnalyticComp(func=f, n_var=n_var), promotes=["*"])
    ...         prob.model.add_design_var("x", lower=0.0, upper=1.0)
    ...         prob.model.add_objective("f")
    ...         prob.driver = SurrogateDriver(n_initial=4, max_evaluations=5, batch_size=1,
    ...                                       infill_pop_size=8, infill_generations=4,
    ...                                       sobol_samples=0, seed=0, progress=False)
    ...         return prob
    ...     return build
    >>> res = HierarchicalOptimization([level(1), (level(2), lambda x: np.c_[x, x])]).run()
    >>> res.sample_level.tolist(), res.n_evaluations
    ([0, 0, 0, 0, 0, 1, 1, 1, 1, 1], 10)
    """

    def __init__(self, levels, new_direction_step=None, new_direction_sides=2):
        levels = list(levels)
        if not levels:
            raise ValueError("`levels` must hold at least one level.")
        if not callable(levels[0]):
            raise TypeError("`levels[0]` must be a callable returning the coarsest problem.")
        for i, lev in enumerate(levels[1:], start=1):
            if not (callable(lev) or (isinstance(lev, tuple) and len(lev) == 2
                                      and callable(lev[0]) and callable(lev[1]))):
                raise TypeError(f"`levels[{i}]` must be a (build, mapping) tuple or a "
                                "callable refine(previous_result).")
        if new_direction_step is not None and not is_step(new_direction_step):
            raise ValueError("`new_direction_step` must be a number in (0, 1] or None, got "
                             f"{plain(new_direction_step)}.")
        if new_direction_sides not in (1, 2):
            raise ValueError(f"`new_direction_sides` must be 1 or 2, got "
                             f"{plain(new_direction_sides)}.")
        self.levels = levels
        self.new_direction_step, self.new_direction_sides = new_direction_step, new_direction_sides

    def _new_direction_cases(self, driver, prior, best, n_coarse):
        """Return the axial design around mapped sample `best` as ``initial_cases``."""
        from omffd.opt.driver_layout import DriverLayout

        if driver.options["initial_cases"] is not None:
            raise ValueError("`new_direction_step` sets the finer levels' `initial_cases`; "
                             "their drivers must not have their own.")
        lay = DriverLayout(driver)
        x = lay.to_scaled("design_var", np.asarray(prior["x"], dtype=float))
        pts = lay.to_model("design_var", new_direction_design(
            x, x[best], lay.lower, lay.upper, float(self.new_direction_step),
            self.new_direction_sides, n_new=max(lay.n_var - n_coarse, 0)))
        return [{name: p[sl].copy() for name, sl in lay.slices.items()} for p in pts]

    def _run_level(self, build, prior, ref_point=None, best=None, n_coarse=None):
        from omffd.opt.surrogate_driver import SurrogateDriver

        prob = build()
        driver = getattr(prob, "driver", None)
        if not isinstance(driver, SurrogateDriver):
            raise TypeError(f"The problem of a level must be driven by a SurrogateDriver, got "
                            f"{type(driver).__name__}.")
        if prob.model.comm is None:  # the model's communicator is set by `setup`
            prob.setup()
        if prior is not None:
            driver.options["prior_samples"] = prior
            if self.new_direction_step is not None and best is None:
                warnings.warn("`new_direction_step`: the previous level has no feasible "
                              "sample to centre the axial design on; the level starts "
                              "without it.", stacklevel=3)
            elif self.new_direction_step is not None:
                prob.final_setup()
                driver.options["initial_cases"] = self._new_direction_cases(
                    driver, prior, best, n_coarse)
        if ref_point is not None and driver.options["ref_point"] is None:
            driver.options["ref_point"] = list(ref_point)  # one hypervolume over the levels
        prob.run_driver()
        result = driver.optimization_result
        prob.cleanup()
        return result

    def run(self, given=()):
        """Run every level.

        Parameters
        ----------
        given : sequence of SurrogateResult, optional
            The results of the first levels from an earlier run of the same levels (e.g.
            kept with :mod:`pickle`): they are not run again, the next level starts from the
            last of them.

        Returns
        -------
        HierarchicalResult
            The result of each level and the joined history.
        """
        from omffd.opt.result import SurrogateResult

        results = list(given)
        n_given = len(results)
        for i, res in enumerate(results):
            if not isinstance(res, SurrogateResult):
                raise TypeError(f"`given[{i}]` must be a SurrogateResult, got "
                                f"{type(res).__name__}.")
        if n_given > len(self.levels):
            raise ValueError(f"`given` holds {n_given} results for {len(self.levels)} levels.")
        for i, lev in enumerate(self.levels):
            if i < n_given:
                continue
            if i == 0:
                build, prior = lev, None
            else:
                build, mapping = lev(results[-1]) if not isinstance(lev, tuple) else lev
                prior = results[-1].prior_samples(mapping)
            ref = results[0].ref_point_model if results else None
            best = results[-1].best_index if results else None
            res = self._run_level(build, prior, ref, best,
                                  results[-1].x.shape[1] if results else None)
            results.append(res)
            _logger.info("level %d: %d variables, %d new evaluations, %d gradients, %d reused. "
                         "%s.", i, res.x.shape[1], res.n_evaluations, res.n_gradients,
                         int(np.sum(res.source != "evaluated")), res.message.split(". ")[0])
            sobols = res.sobol if isinstance(res.sobol, list) else [res.sobol]
            for sob in [sob for sob in sobols if sob is not None]:
                _logger.info("level %d significance:\n%s", i, sob.table())
        return HierarchicalResult(levels=results)
