"""Result object of :class:`omffd.opt.hierarchical.HierarchicalOptimization`."""

from dataclasses import dataclass

import numpy as np

from omffd.opt.hypervolume_indicator import hypervolume

__all__ = ["HierarchicalResult"]


@dataclass
class HierarchicalResult:
    """The results of the successive levels of a hierarchical optimization.

    Attributes
    ----------
    levels : list of SurrogateResult
        One result per level, coarse to fine. The samples of level ``i`` start with every
        sample of level ``i - 1`` (source ``"prior"``), mapped into its design space, with
        every objective.
    """

    levels: list

    @property
    def n_obj(self):
        """Number of objectives (int)."""
        return self.levels[0].n_obj

    @property
    def best_level(self):
        """Index of the level holding the best feasible sample (int).

        For several objectives, the last level: it holds every sample of every level.
        """
        if self.n_obj > 1:
            return len(self.levels) - 1
        return int(np.argmin([r.best_f for r in self.levels]))

    @property
    def best_f(self):
        """Best feasible objective over all levels (float, scaled; one objective)."""
        if self.n_obj > 1:
            raise ValueError("`best_f` is for one objective; use `levels[-1].pareto_f`.")
        return float(min(r.best_f for r in self.levels))

    @property
    def n_evaluations(self):
        """Model evaluations run over all levels (int)."""
        return int(sum(r.n_evaluations for r in self.levels))

    def history(self):
        """Return the optimization history over the levels, one entry per evaluation.

        Returns
        -------
        level : (n,) ndarray of int
            Level of each evaluation.
        best : (n,) ndarray
            Best feasible objective after each evaluation; for several objectives the
            hypervolume (scaled) of the feasible evaluations so far, against the reference
            point of the first level.
        """
        level, vals, feas = [], [], []
        for i, res in enumerate(self.levels):
            new = res.source != "prior"
            level.append(np.full(int(new.sum()), i))
            vals.append(res.f[new])
            feas.append(res.feasible[new])
        level, vals, feas = np.concatenate(level), np.concatenate(vals), np.concatenate(feas)
        if self.n_obj == 1:
            return level, np.minimum.accumulate(np.where(feas, vals, np.inf))
        ref = self.levels[0].ref_point
        hv = [hypervolume(vals[: i + 1][feas[: i + 1]], ref) for i in range(vals.shape[0])]
        return level, np.array(hv)
