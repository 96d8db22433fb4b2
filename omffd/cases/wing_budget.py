"""Evaluation budgets of the ``omffd wing`` run (Sec. V.C of the seed paper: 81 + 80 + 80)."""

import copy
from dataclasses import asdict, dataclass, field

from omffd._messages import plain

__all__ = ["COARSE_OPTIONS", "FINE_OPTIONS", "WingBudget"]

#: Driver options of the coarse level without gradients in the ``default`` and ``paper``
#: budgets: single points of largest log EI (polished from 40 starts, as egobox's) over the
#: first quarter of the infill budget, batches of four (the least predicted objective and the
#: largest log EI, both polished, then two kriging-believer points) to half of it, then single
#: points of least predicted objective, polished (measured with
#: ``benchmarks/bench_wing_peers.py``, docs/opt.rst; ``omffd wing`` in docs/wing.rst).
COARSE_OPTIONS = {"polish_after": 0.0, "infill_polish": 40,
                  "batch_schedule": [[0.0, 1, "ei"], [0.25, 4, "mean"], [0.5, 1]]}

#: Driver options of the fine level without gradients in the ``default`` and ``paper``
#: budgets: after the axial design along the new directions (``new_direction_step``), single
#: points of least predicted objective, polished from 40 starts. The coarse level has
#: explored the space the fine level starts in; the fine level converges (measured with
#: ``benchmarks/bench_wing_peers.py --hierarchical``, docs/opt.rst).
FINE_OPTIONS = {"polish_after": 0.0, "infill_polish": 40, "batch_size": 1,
                "first_point": "mean"}


#: Driver options the study sets itself (from the counts, the seed, the earlier level).
_SET_BY_STUDY = ("n_initial", "max_evaluations", "seed", "gradients", "prior_samples",
                 "initial_cases")


@dataclass(frozen=True)
class WingBudget:
    """Counts and effort of the hierarchical wing optimization and of its reference.

    Attributes
    ----------
    name : str
        ``"quick"``, ``"default"`` or ``"paper"`` (or a user label).
    n_initial : int
        Latin hypercube samples of the coarse level.
    coarse_infill, fine_infill : int
        Infill evaluations of the coarse and the fine level (the fine level starts from
        every coarse sample, mapped, and evaluates only its infill points).
    batch_size : int
        Infill points per cycle.
    n_start : int
        Multistarts of the kriging hyperparameter fit.
    infill_pop_size, infill_generations : int
        NSGA-II effort of each infill search.
    sobol_samples : int
        Base sample of the significance (Sobol) analysis at the end of each level.
    reference_maxiter : int
        Iterations of the SLSQP reference (0 skips it).
    coarse_options : dict
        Further driver options of the coarse level when it runs without the model's
        gradients (:data:`COARSE_OPTIONS` in the ``default`` and ``paper`` budgets; with
        gradients the level has ``WingStudy``'s gradient options instead).
    fine_options : dict
        The same for the fine level (:data:`FINE_OPTIONS` in the ``default`` and ``paper``
        budgets).
    new_direction_step : float or None
        Without gradients, the fine level starts with an axial design around the best
        mapped coarse sample along the directions the coarse samples do not span, this
        fraction of each range (:class:`~omffd.opt.hierarchical.HierarchicalOptimization`'s
        ``new_direction_step``; 0.1 in the ``default`` and ``paper`` budgets: 16 of the fine
        level's 80 evaluations); None: none. With gradients the mapped samples' fine-space
        derivatives inform those directions instead.
    fine_surrogate : {"KRG", "KPLS"}
        Kriging model of the fine level (KPLS: 4 partial-least-squares components, far
        cheaper to fit at 17 variables). The predefined budgets use ``KPLS``: the coarse
        samples the fine level starts from all lie in the 9-dimensional subspace of the
        coarse parameterization, so ordinary kriging's own length scales along the 8 new
        directions are not determined by them, while KPLS ties every direction's length
        scale to a few components fitted on all the data (``docs/wing.rst``).

    Examples
    --------
    >>> WingBudget.named("paper").n_initial, WingBudget.named("paper").fine_infill
    (81, 80)
    """

    name: str
    n_initial: int
    coarse_infill: int
    fine_infill: int
    batch_size: int = 4
    n_start: int = 2
    infill_pop_size: int = 100
    infill_generations: int = 100
    sobol_samples: int = 512
    reference_maxiter: int = 200
    fine_surrogate: str = "KRG"
    coarse_options: dict = field(default_factory=dict, hash=False)
    fine_options: dict = field(default_factory=dict, hash=False)
    new_direction_step: float | None = None

    def __post_init__(self):
        """Validate the counts and the level options (each kept as a copy of its own)."""
        from omffd.opt.driver_options import optimizer_options
        from omffd.opt.new_direction_design import is_step

        for key in ("coarse_options", "fine_options"):
            val = getattr(self, key)
            if not isinstance(val, dict):
                raise ValueError(f"budget {key} must be a dict of driver options, got "
                                 f"{plain(val)}")
            owned = sorted(set(val) & set(_SET_BY_STUDY + (
                ("surrogate",) if key == "fine_options" else ())))
            if owned:
                raise ValueError(f"budget {key} must not set {', '.join(owned)}: the budget's "
                                 f"counts, fine_surrogate and the study's seed and samples "
                                 f"set them")
            optimizer_options(**val)  # the error names the option
            object.__setattr__(self, key, copy.deepcopy(val))
        step = self.new_direction_step
        if step is not None and not is_step(step):
            raise ValueError(f"budget new_direction_step must be a number in (0, 1] or None, "
                             f"got {plain(step)}")
        if self.fine_surrogate not in ("KRG", "KPLS"):
            raise ValueError(f"budget fine_surrogate must be 'KRG' or 'KPLS', got "
                             f"{plain(self.fine_surrogate)}")
        for key in ("n_initial", "coarse_infill", "fine_infill", "batch_size", "n_start",
                    "infill_pop_size", "infill_generations", "sobol_samples",
                    "reference_maxiter"):
            val = getattr(self, key)
            low = 1 if key in ("n_initial", "batch_size", "n_start") else 0
            if not isinstance(val, int) or isinstance(val, bool) or val < low:
                raise ValueError(f"budget {key} must be an integer >= {low}, got {plain(val)}")
        if self.n_initial < 3:
            raise ValueError(f"budget n_initial must be >= 3 to fit a first model, got "
                             f"{self.n_initial}")

    @classmethod
    def named(cls, name):
        """Return one of the predefined budgets.

        Parameters
        ----------
        name : {"quick", "default", "paper"}
            ``paper``: the seed paper's counts (81 LHS + 80 coarse infill + 80 fine infill)
            with full effort (2 multistarts, NSGA-II 100 x 100, SLSQP up to 200
            iterations; ``KRG`` at the 9-variable level, ``KPLS`` at the 17-variable one);
            ``default``: the same counts and models with less effort per cycle (one
            multistart, NSGA-II 60 x 50, SLSQP up to 100 iterations; the measured times are
            in ``omffd wing --help``); ``quick``: a smoke run of about a minute.

        Returns
        -------
        WingBudget
            A copy: changing its ``coarse_options`` or ``fine_options`` changes neither the
            predefined budget nor :data:`COARSE_OPTIONS` and :data:`FINE_OPTIONS`.
        """
        if name not in BUDGETS:
            raise ValueError(f"budget must be one of {sorted(BUDGETS)}, got {name!r}")
        return copy.deepcopy(BUDGETS[name])

    @property
    def coarse_evaluations(self):
        """int: Model evaluations of the coarse level."""
        return self.n_initial + self.coarse_infill

    def as_dict(self):
        """Return the fields as a dict (for ``summary.json``).

        Returns
        -------
        dict
            Field name to value.
        """
        return asdict(self)


BUDGETS = {
    "quick": WingBudget("quick", n_initial=12, coarse_infill=4, fine_infill=4, batch_size=4,
                        n_start=1, infill_pop_size=24, infill_generations=10, sobol_samples=64,
                        reference_maxiter=4),
    "default": WingBudget("default", n_initial=81, coarse_infill=80, fine_infill=80,
                          batch_size=4, n_start=1, infill_pop_size=60, infill_generations=50,
                          sobol_samples=256, reference_maxiter=100, fine_surrogate="KPLS",
                          coarse_options=COARSE_OPTIONS, fine_options=FINE_OPTIONS,
                          new_direction_step=0.1),
    "paper": WingBudget("paper", n_initial=81, coarse_infill=80, fine_infill=80,
                        fine_surrogate="KPLS", coarse_options=COARSE_OPTIONS,
                        fine_options=FINE_OPTIONS, new_direction_step=0.1),
}
