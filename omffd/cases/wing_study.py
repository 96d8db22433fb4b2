"""The hierarchical wing drag minimization of the seed paper's Sec. V, end to end.

Two :class:`~omffd.opt.surrogate_driver.SurrogateDriver` levels run under
:class:`~omffd.opt.hierarchical.HierarchicalOptimization`: the coarse parameterization (9
variables: x and z of the kink and tip pilots, and the angle of attack) from a Latin hypercube
and the trimmed baseline (a known feasible design, given as a prior sample) plus infill, then
the fine one (17 variables: the 60 % and 80 % pilots added, or 8 chosen by the coarse
significance, :class:`~omffd.cases.wing_adaptive.AdaptivePilots`), which starts from every coarse
sample mapped into its design space (same geometry, not re-evaluated) and adds its own
infill. The objective is the drag in counts, the constraints ``CL >= 0.5`` (both on the fixed
reference area) and, with the design constraint set, the spar thickness and leading-edge
radius. A gradient-based reference (SLSQP with the analytic totals,
from the trimmed baseline) on the fine parameterization tells how close the surrogate gets
to a local optimum.

Everything a run produces goes into one results folder: the recorder file of every level
and attempt (``coarse.<k>.sql``, ``fine.<k>.sql``, ``reference.sql``), a ``run.json``
manifest (:class:`~omffd.cases.wing_run_folder.WingRunFolder`), and the report written by
:mod:`omffd.cases.wing_report`. A run that was
interrupted (Ctrl-C, a kill) continues with ``restart=True``: the earlier recorder files are
read back, nothing is evaluated twice and only the in-flight evaluation is lost.
"""

import logging
import os
import time

import numpy as np

from omffd._messages import plain
from omffd._openmdao import om
from omffd.aero.wing_geometry import WingGeometry
from omffd.aero.wing_model import WingModel
from omffd.aero.wing_parameterization import ALPHA_BOUNDS, WingParameterization
from omffd.cases.wing_adaptive import AdaptivePilots
from omffd.cases.wing_budget import WingBudget
from omffd.cases.wing_evaluator import WingEvaluator
from omffd.cases.wing_reference import run_reference
from omffd.cases.wing_run_folder import SURROGATE_CONSTRAINTS, WingRunFolder
from omffd.cases.wing_study_result import WingStudyResult
from omffd.io.atomic_file import AtomicFile
from omffd.opt.hierarchical import HierarchicalOptimization
from omffd.opt.surrogate_driver import SurrogateDriver

__all__ = ["WingStudy"]

_logger = logging.getLogger(__name__)

#: Lift constraint of Sec. V.A (fixed reference area).
CL_MIN = 0.5
#: Tolerance on the lift constraint of a design called feasible in the table.
CL_TOL = 1e-6
#: Constraint sets: the design team's (spar thickness, leading-edge radius) or the paper's.
CONSTRAINT_SETS = ("design", "paper")
#: Driver options of each surrogate level with ``gradients``: the derivatives the GEK fits
#: (those nearest the incumbent) and the share of the infill budget left to SLSQP on the
#: model from the best sample (the coarse level's last 20 of 80, the fine level's last 40):
#: the settings measured in docs/wing.rst.
GRADIENT_OPTIONS = {"coarse": {"gek_max_gradients": 80, "gradient_polish": 0.25},
                    "fine": {"gek_max_gradients": 80, "gradient_polish": 0.5}}
#: Lower bounds of the design constraints: spar thickness and leading-edge radius over the
#: baseline's.
THICKNESS_MIN, LE_RADIUS_MIN = 1.0, 0.9
#: Spanwise stations added by the fine level (Fig. 20).
FINE_STATIONS = (0.6, 0.8)
#: How the fine level is chosen: the paper's (human) choice or by significance.
LEVELS = ("human", "adaptive")
#: Scaling: pilot displacements in centimetres for the drivers; the surrogate levels see the
#: drag in counts (so their progress reads in counts), SLSQP per hundred counts.
_PILOT_REF, _CD_REF = 0.01, 100.0


def _memoized(func):
    """Remember the last call of an array function (keyed on the array's bytes)."""
    last = {}

    def wrapper(x):
        x = np.ascontiguousarray(x, dtype=float)
        key = (x.shape, x.tobytes())
        if last.get("key") != key:
            last["key"], last["value"] = key, func(x)
        return last["value"].copy()

    return wrapper


class WingStudy:
    """Set up and run the hierarchical optimization, its reference and the baseline.

    Parameters
    ----------
    out : str or os.PathLike
        Results folder. It must not hold another run unless ``restart`` is True.
    budget : str or WingBudget
        ``"quick"``, ``"default"``, ``"paper"`` or a :class:`WingBudget`.
    seed : int
        Seed of the Latin hypercube, the kriging fits and the infill searches: the same seed
        gives the same table.
    restart : bool
        Continue the run recorded in ``out`` (same budget and seed).
    reference : bool
        Run the gradient-based reference.
    progress : bool
        Progress bars of the surrogate levels (when the driver has them) and of the
        gradient-based reference, shown when the standard error stream is a terminal.
    geometry : WingGeometry, optional
        The baseline wing (default the DLR-F4, :meth:`WingGeometry.dlr_f4`).
    constraints : {"design", "paper"}
        ``"design"``: besides ``CL >= 0.5`` (and the volume, held by the parameterization),
        the spar thickness at 15 % and 65 % chord of 7 spanwise stations at least the
        baseline's and the leading-edge radius at least 90 % of it
        (:class:`~omffd.aero.wing_design_constraints.WingDesignConstraints`; every station's
        ratio is a constraint of every level, see ``surrogate_constraints``); ``"paper"``:
        the seed paper's set, the volume only.
    wave_drag : {"strip", "oas"}
        The wing model's wave drag (:class:`~omffd.aero.wing_model.WingModel`).
    levels : {"human", "adaptive"}
        ``"human"``: the fine level adds the pilots at 60 % and 80 % span, the paper's user's
        choice; ``"adaptive"``: as many variables (8), chosen when the coarse level ends by
        its Sobol indices, no two pilots of one edge and direction closer in span than the
        lattice's layers (:class:`~omffd.cases.wing_adaptive.AdaptivePilots`; the budget's
        ``sobol_samples`` must not be 0). Then ``study.fine`` becomes that level and
        ``study.adaptive`` (else None) the choice, kept in ``run.json`` (a restart reuses it)
        and written to ``fine_pilots.md``.
    gradients : bool
        The surrogate levels also compute the model's total derivatives at every sample (and
        the fine level at every mapped coarse sample), fit gradient-enhanced kriging (the
        driver's option ``gradients``) and end with a gradient-based polish of their best
        sample on the model itself (:data:`GRADIENT_OPTIONS`).
    surrogate_constraints : {"station", "ks", "min"}
        What the surrogate levels constrain with the design constraint set: every station's
        ratio (``"station"``, the default: 21 kriging models, one per ratio), the
        Kreisselmeier-Steinhauser aggregate of each kind (``"ks"``) or the smallest ratio of
        each kind (``"min"``). The gradient-based reference always has every station. The
        two aggregates, one model each, are cheaper per cycle but let the surrogate levels
        find little (measured in docs/wing.rst): the smallest ratio switches stations
        (a kink no kriging model follows), the aggregate may lie ``ln(K) / rho`` above it.
        Kept in ``run.json``: a restart with another form is refused
        (:class:`~omffd.cases.wing_run_folder.WingRunFolder`).

    Examples
    --------
    A study set up in a new results folder (:meth:`run` would take a minute with the quick
    budget); a second study in the same folder must continue the first:

    >>> import os, tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = os.path.join(tmp, "run")
    ...     study = WingStudy(out, "quick", seed=1)
    ...     print(study.coarse.n_dv, study.fine.n_dv, os.listdir(out))
    ...     try:
    ...         WingStudy(out, "quick", seed=1)
    ...     except ValueError as err:
    ...         print(str(err).split("; ")[1])
    8 16 ['run.json']
    continue it with --restart or choose another --out
    """

    def __init__(self, out, budget="default", *, seed=0, restart=False, reference=True,
                 progress=True, geometry=None, constraints="design", wave_drag="strip",
                 levels="human", gradients=False, surrogate_constraints="station"):
        for name, val, allowed in (("constraints", constraints, CONSTRAINT_SETS),
                                   ("wave_drag", wave_drag, ("strip", "oas")),
                                   ("levels", levels, LEVELS),
                                   ("surrogate_constraints", surrogate_constraints,
                                    tuple(SURROGATE_CONSTRAINTS))):
            if val not in allowed:
                raise ValueError(f"{name} must be one of {list(allowed)}, got {plain(val)}")
        self.constraints, self.wave_drag, self.levels = constraints, wave_drag, levels
        self.gradients, self.surrogate_constraints = gradients, surrogate_constraints
        self.out = os.path.abspath(os.fspath(out))
        self.budget = budget if isinstance(budget, WingBudget) else WingBudget.named(budget)
        if levels == "adaptive" and self.budget.sobol_samples == 0:
            raise ValueError(f"levels 'adaptive' needs the coarse Sobol indices; budget "
                             f"{self.budget.name} has sobol_samples 0")
        if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {plain(seed)}")
        self.seed, self.restart, self.reference, self.progress = seed, restart, reference, progress
        self.geometry = WingGeometry.dlr_f4() if geometry is None else geometry
        self.folder = WingRunFolder(self.out, self.budget, seed, constraints, wave_drag,
                                    restart, surrogate_constraints)
        self.manifest = self.folder.manifest
        recorded = self.manifest.setdefault("levels", "human" if restart else levels)
        if recorded != levels:
            raise ValueError(f"cannot restart: the run in {self.out!r} has levels {recorded!r}"
                             f", not {levels!r}; continue it with --levels {recorded}")
        self.folder.save()
        self.coarse = WingParameterization.coarse(self.geometry)
        self.fine, self._fine_map = self.coarse.refine(FINE_STATIONS)
        self.mapping = _memoized(self._fine_map)
        self.adaptive = None
        self._baseline_sample = None                 # set by run(): the trimmed baseline

    # ------------------------------------------------------------------ problems
    def _driver(self, level, **options):
        budget = self.budget
        merged = dict(batch_size=budget.batch_size, n_start=budget.n_start,
                      infill_pop_size=budget.infill_pop_size,
                      infill_generations=budget.infill_generations,
                      sobol_samples=budget.sobol_samples, seed=self.seed,
                      gradients=self.gradients)
        merged.update(GRADIENT_OPTIONS[level] if self.gradients else
                      budget.coarse_options if level == "coarse" else budget.fine_options)
        merged.update(options)
        driver = SurrogateDriver(**merged)
        driver.options["progress"] = self.progress
        driver.options["progress_label"] = level
        path, previous = self.folder.new_recorder(level)
        if previous:
            driver.options["restart_from"] = previous
        driver.add_recorder(om.SqliteRecorder(path, record_viewer_data=False))
        return driver

    @property
    def model_options(self):
        """dict: Options of every :class:`~omffd.aero.wing_model.WingModel` of the study."""
        return {"wave_drag": self.wave_drag,
                "design_constraints": self.constraints == "design"}

    def _design_outputs(self, per_station=False):
        """Return the names of the design-constraint outputs a level constrains."""
        if self.constraints != "design":
            return ()
        return SURROGATE_CONSTRAINTS["station" if per_station else self.surrogate_constraints]

    def _problem(self, param, cd_ref=1.0, per_station=False):
        # group_by_pre_opt_post=False: no separate run of the components off the objective's
        # path after the driver (a restarted level that evaluates nothing would run them on
        # the never-computed mesh: 0/0 in OpenAeroStruct's sectional lift coefficients)
        prob = om.Problem(WingModel(parameterization=param, **self.model_options),
                          reports=False, group_by_pre_opt_post=False)
        model = prob.model
        model.add_design_var("pilot_disp", lower=param.lower, upper=param.upper,
                             ref=_PILOT_REF)
        model.add_design_var("alpha", lower=ALPHA_BOUNDS[0], upper=ALPHA_BOUNDS[1])
        model.add_objective("CD_counts", ref=cd_ref)
        model.add_constraint("CL", lower=CL_MIN)
        for name, low in zip(self._design_outputs(per_station), (THICKNESS_MIN, LE_RADIUS_MIN)):
            model.add_constraint(name, lower=low)
        return prob

    def build_coarse(self):
        """Return the coarse level's problem.

        Returns
        -------
        openmdao.api.Problem
            The 9-variable problem, its SurrogateDriver and recorder attached (not set up).
        """
        prob = self._problem(self.coarse)
        prob.driver = self._driver("coarse", n_initial=self.budget.n_initial,
                                   max_evaluations=self.budget.coarse_evaluations)
        if self._baseline_sample is not None:
            prob.driver.options["prior_samples"] = self._baseline_sample
        return prob

    def _prior_from(self, base):
        """Return the trimmed baseline as the coarse level's prior sample (a feasible one)."""
        c = np.concatenate([np.ravel(base[n]) for n in ("CL", *self._design_outputs())])
        return {"x": np.r_[np.zeros(self.coarse.n_dv), base["alpha"]][None, :],
                "f": np.array([[base["CD"]]]), "c": c[None, :],
                "success": np.array([True])}

    def build_fine(self):
        """Return the fine level's problem.

        Returns
        -------
        openmdao.api.Problem
            The 17-variable problem, its SurrogateDriver and recorder attached (not set up).
        """
        prob = self._problem(self.fine)
        prob.driver = self._driver("fine", n_initial=0, max_evaluations=self.budget.fine_infill,
                                   surrogate=self.budget.fine_surrogate)
        return prob

    def _choose_fine(self, coarse_result):
        """Choose the adaptive fine level from the coarse significance (or the recorded one)."""
        if self.manifest.get("adaptive") is not None:      # a restart keeps its choice
            choice = AdaptivePilots.from_dict(self.manifest["adaptive"])
        else:
            choice = AdaptivePilots.choose(
                coarse_result.sobol, self.coarse.stations, n_select=4 * len(FINE_STATIONS),
                min_spacing=AdaptivePilots.layer_spacing(self.coarse))
            self.manifest["adaptive"] = choice.as_dict()
            self.folder.save()
        self.adaptive, (self.fine, fine_map) = choice, self.coarse.refine(
            *choice.refine_arguments())
        self.mapping = _memoized(fine_map)
        with AtomicFile(self.folder.path("fine_pilots.md")) as tmp, open(tmp, "w") as f:
            f.write(choice.markdown() + "\n")

    def _refine(self, coarse_result):
        """Return the fine level's builder and map, bounds widened to the mapped samples."""
        if self.levels == "adaptive":
            self._choose_fine(coarse_result)
        self.fine, widened = self.fine.hold(
            self.mapping(coarse_result.x_model)[:, :self.fine.n_dv])
        if widened:
            _logger.warning("fine level: bounds of %s widened to hold the mapped coarse "
                            "samples", widened)
        return self.build_fine, self.mapping

    # ------------------------------------------------------------------ runs
    def run_levels(self):
        """Run the coarse and the fine level.

        Without gradients the fine level starts with the budget's axial design along its new
        directions (``new_direction_step``).

        Returns
        -------
        HierarchicalResult
        """
        step = None if self.gradients else self.budget.new_direction_step
        with self.folder.openmdao_workdir():
            return HierarchicalOptimization([self.build_coarse, self._refine],
                                            new_direction_step=step).run()

    def baseline(self, evaluator):
        """Return the baseline trimmed to ``CL = 0.5``.

        Parameters
        ----------
        evaluator : WingEvaluator
            The evaluator of the level to use (zero pilot displacements).

        Returns
        -------
        dict
            As :meth:`WingEvaluator.evaluate`, named ``"baseline"``.
        """
        zero = np.zeros(evaluator.parameterization.n_dv)
        alpha = evaluator.trim(zero, CL_MIN)
        return evaluator.evaluate(zero, alpha, "baseline")

    def run_reference(self, alpha0):
        """SLSQP on the fine parameterization with the analytic totals, from the baseline.

        Parameters
        ----------
        alpha0 : float
            Starting angle of attack (the trimmed baseline's), degrees.

        Returns
        -------
        dict
            ``pilot_disp``, ``alpha``, ``success``, ``iterations`` (SLSQP's),
            ``model_evaluations``, ``gradient_evaluations``, ``time`` (s), ``maxiter``,
            ``status`` and ``message`` (SciPy's), ``verdict`` (how it ended, words), ``CD``
            (counts) and ``CL`` of the last model run.
        """
        with self.folder.openmdao_workdir():
            out = run_reference(self._problem(self.fine, cd_ref=_CD_REF, per_station=True),
                                alpha0, self.budget.reference_maxiter,
                                path=self.folder.path("reference.sql"), progress=self.progress)
        feasible = out["CL"] >= CL_MIN - CL_TOL
        (_logger.info if out["success"] and feasible else _logger.warning)(
            "gradient-based reference (SLSQP) %s: C_D %.1f counts at C_L %.4f (%s), %d "
            "model and %d gradient evaluations in %.0f s", out["verdict"], out["CD"],
            out["CL"], "feasible" if feasible else f"below the required {CL_MIN}",
            out["model_evaluations"], out["gradient_evaluations"], out["time"])
        return out

    def run(self):
        """Run everything (or what a restart still misses) and return the results.

        Returns
        -------
        WingStudyResult
            The levels, the evaluated designs of the table, the reference and the timings.
        """
        t0 = time.perf_counter()
        evaluator = WingEvaluator(self.fine, **self.model_options)
        base = self.baseline(evaluator)
        self._baseline_sample = self._prior_from(base)
        levels = self.run_levels()
        t_levels = time.perf_counter() - t0
        if self.adaptive is not None:         # the adaptive level has its own pilots
            evaluator = WingEvaluator(self.fine, **self.model_options)
            base = evaluator.evaluate(np.zeros(self.fine.n_dv), base["alpha"], "baseline")
        designs = [base]
        for i, label in enumerate(("coarse", "fine")):
            res = levels.levels[i]
            if res.best_index is None:
                _logger.warning("%s level: no feasible sample", label)
                continue
            best = res.design()
            x, alpha = best["pilot_disp"], float(np.ravel(best["alpha"])[0])
            if label == "coarse":
                x = self.mapping(np.r_[x, alpha][None, :])[0, :self.fine.n_dv]
            designs.append(evaluator.evaluate(x, alpha, label))
        reference = None
        if self.reference and self.budget.reference_maxiter > 0:
            reference = self.manifest.get("reference")
            if reference is None:
                reference = self.run_reference(base["alpha"])
                self.manifest["reference"] = reference
                self.folder.save()
            designs.append(evaluator.evaluate(reference["pilot_disp"], reference["alpha"],
                                              "gradient"))
        self.manifest["complete"] = True
        self.folder.save()
        return WingStudyResult(levels=levels, designs=designs, reference=reference,
                               timings={"levels": t_levels,
                                        "total": time.perf_counter() - t0})
