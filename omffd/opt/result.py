"""Result object of :class:`omffd.opt.surrogate_driver.SurrogateDriver`."""

from dataclasses import dataclass, field

import numpy as np

__all__ = ["SurrogateResult"]


@dataclass
class SurrogateResult:
    """All samples and the outcome of a surrogate-based optimization.

    Design variables, objective and constraints are given both in the driver's scaled space
    (``x``, ``f``, ``c``: the values and bounds seen by the driver after
    ``ref``/``ref0``/``scaler``/``adder`` scaling) and unscaled (``x_model``, ``f_model``,
    ``c_model``, in the units given to ``add_design_var``/``add_objective``/
    ``add_constraint``), one column per scalar entry; :meth:`design` returns a sample per
    variable.

    Attributes
    ----------
    x : (n, n_var) ndarray
        Every sample, in the order it was obtained (prior, restarted, then evaluated).
    f : (n,) ndarray
        Objective, NaN for a failed evaluation.
    c : (n, n_con) ndarray
        Constraint values, NaN for a failed evaluation.
    x_model, f_model, c_model : ndarray
        The same, unscaled.
    violation : (n,) ndarray
        Total constraint violation, ``inf`` for a failed evaluation.
    success : (n,) ndarray of bool
        Whether the evaluation succeeded (no ``AnalysisError`` and finite responses).
    source : (n,) ndarray of str
        ``"prior"`` (mapped from a coarser level), ``"restart"`` (read from a previous
        recorder file) or ``"evaluated"`` (run by this driver).
    cycle : (n,) ndarray of int
        Cycle in which the sample was evaluated (0 for the initial design, -1 for prior and
        restarted samples).
    front_x, front_mean, front_ei : ndarray
        Pareto front (predicted objective, EI) of the last infill search.
    history : list of dict
        One entry per cycle: ``cycle``, ``n_evaluations``, ``best``, ``max_ei``, ``time``.
    desvar_slices : dict
        Column slice of each design variable in ``x``.
    sobol : SobolIndices or None
        Significance of the design variables from the final objective model.
    converged : bool
        Whether the run stopped on the EI criterion rather than on its budget.
    n_evaluations : int
        Model evaluations run by this driver (restarted and prior samples excluded).
    feasibility_tol : float
        Constraint violation (scaled) accepted as feasible.
    failed : bool
        True when no sample is feasible (``best_f`` is then ``inf``); ``message`` says why.
    message : str
        Outcome of the run: the best design, or why there is none, and what the model holds
        at the end (see the driver's ``final_state`` option).
    """

    x: np.ndarray
    f: np.ndarray
    c: np.ndarray
    x_model: np.ndarray
    f_model: np.ndarray
    c_model: np.ndarray
    violation: np.ndarray
    success: np.ndarray
    source: np.ndarray
    cycle: np.ndarray
    front_x: np.ndarray
    front_mean: np.ndarray
    front_ei: np.ndarray
    desvar_slices: dict
    history: list = field(default_factory=list)
    sobol: object = None
    converged: bool = False
    n_evaluations: int = 0
    feasibility_tol: float = 1e-6
    failed: bool = False
    message: str = ""

    @property
    def feasible(self):
        """(n,) ndarray of bool: successful samples satisfying every constraint."""
        return self.success & (self.violation <= self.feasibility_tol)

    @property
    def best_index(self):
        """Index (int) of the best feasible sample, None if there is none."""
        idx = np.flatnonzero(self.feasible)
        if idx.size == 0:
            return None
        return int(idx[np.argmin(self.f[idx])])

    @property
    def best_x(self):
        """(n_var,) ndarray or None: scaled design variables of the best feasible sample."""
        i = self.best_index
        return None if i is None else self.x[i].copy()

    @property
    def best_f(self):
        """float: objective of the best feasible sample (``inf`` if there is none)."""
        i = self.best_index
        return np.inf if i is None else float(self.f[i])

    def design(self, index=None):
        """Return a sample's design variables unscaled, as a dict of arrays.

        Parameters
        ----------
        index : int, optional
            Sample index; default the best feasible sample.

        Returns
        -------
        dict
            Design variable name to value (unscaled).
        """
        index = self.best_index if index is None else index
        if index is None:
            raise ValueError("There is no feasible sample; pass `index` explicitly.")
        return {name: self.x_model[index, sl].copy() for name, sl in self.desvar_slices.items()}

    def prior_samples(self, mapping=None):
        """Return the samples as the ``prior_samples`` option of a (finer) driver.

        Parameters
        ----------
        mapping : callable, optional
            ``mapping(x_model) -> x_model_fine`` maps the (n, n_var) unscaled design points into
            the design space of the next level; default the identity.

        Returns
        -------
        dict
            ``x``, ``f``, ``c`` (unscaled) and ``success`` of every sample.
        """
        x = self.x_model if mapping is None else np.asarray(mapping(self.x_model.copy()))
        if x.ndim != 2 or x.shape[0] != self.x_model.shape[0]:
            raise ValueError(f"`mapping` must return {self.x_model.shape[0]} rows, got "
                             f"shape {x.shape}.")
        return {"x": x, "f": self.f_model.copy(), "c": self.c_model.copy(),
                "success": self.success.copy()}

    def best_history(self):
        """Return the best feasible objective after each sample, (n,) ndarray (inf before)."""
        vals = np.where(self.feasible, self.f, np.inf)
        return np.minimum.accumulate(vals) if vals.size else vals
