"""The best samples of a surrogate run: feasible front, incumbent, best value.

:class:`SampleOutcome` is the part of :class:`~omffd.opt.surrogate_optimizer.SurrogateOptimizer`
that reads its samples for the outcome; it needs the attributes ``samples`` (SampleSet),
``space`` (OptimizerSpace), ``options`` (with ``feasibility_tol``) and ``ref_point``.
"""

import numpy as np

from omffd.opt.hypervolume_indicator import hypervolume

__all__ = ["SampleOutcome"]


class SampleOutcome:
    """Feasible front, incumbent and best value of the samples of a run (a base class).

    Examples
    --------
    >>> from omffd.opt.optimizer_space import OptimizerSpace
    >>> from omffd.opt.sample_set import SampleSet
    >>> out = SampleOutcome()
    >>> out.space, out.options = OptimizerSpace([0.0], [1.0], 1, [], []), {"feasibility_tol": 0}
    >>> out.samples, out.ref_point = SampleSet(1, 0), None
    >>> for x in (0.2, 0.7, 0.4):
    ...     out.samples.add([x], (x - 0.5) ** 2, [], True, "evaluated", 0)
    >>> out.incumbent(), round(out.best(), 6)
    (2, 0.01)
    """

    def _feasible_args(self):
        return self.space.con_lower, self.space.con_upper, self.options["feasibility_tol"]

    def pareto(self):
        """Return the feasible non-dominated samples.

        Returns
        -------
        (p,) ndarray of int
            Their indices, by first objective.
        """
        return self.samples.pareto(*self._feasible_args())

    def incumbent(self):
        """Return the best sample (the compromise for several objectives).

        Returns
        -------
        int or None
            Its index (see :meth:`SampleSet.incumbent`), None if every sample failed.
        """
        return self.samples.incumbent(*self._feasible_args())

    def best(self):
        """Return the best feasible objective (one objective) or hypervolume (several).

        Returns
        -------
        float
            ``inf`` without a feasible sample; 0 before the reference point is known.
        """
        s, front = self.samples, self.pareto()
        if self.space.n_obj > 1:
            return hypervolume(s.f[front], self.ref_point) if self.ref_point is not None else 0.0
        return float(s.f[front[0], 0]) if front.size else np.inf
