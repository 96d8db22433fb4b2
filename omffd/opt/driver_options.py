"""Options of the surrogate optimization, declared in one place.

:func:`declare_driver_options` declares them on the options dictionary of
:class:`~omffd.opt.surrogate_driver.SurrogateDriver`; :func:`optimizer_options` checks the
same options, less the OpenMDAO-only ones (:data:`DRIVER_ONLY`), for
:class:`~omffd.opt.surrogate_optimizer.SurrogateOptimizer`, without OpenMDAO.
"""

import os

import numpy as np

from omffd._messages import plain
from omffd.opt.batch_schedule import check_batch_schedule

__all__ = ["DRIVER_ONLY", "OPTIMIZER_OPTIONS", "declare_driver_options", "optimizer_options"]

#: Options of the driver that only make sense with an OpenMDAO model: the user's initial cases
#: by variable name, recorder files, unscaled prior samples, the feasible band of equality
#: constraints, the model's final state and the progress bar.
DRIVER_ONLY = ("initial_cases", "restart_from", "prior_samples", "equality_tol", "final_state",
               "progress", "progress_label")


class _Declarations:
    """Collects what :func:`declare_driver_options` declares (an OptionsDictionary stand-in)."""

    def __init__(self):
        self.specs = {}

    def declare(self, name, default=None, **spec):
        self.specs[name] = dict(spec, default=default)


def _check(name, value, spec):
    """Raise if `value` is not allowed by the declaration `spec` of option `name`."""
    if value is None:
        if spec.get("allow_none"):
            return value
        raise TypeError(f"Option `{name}` must not be None.")
    values, types = spec.get("values"), spec.get("types")
    if values is not None:
        if not any(value is v or (type(value) is type(v) and value == v) for v in values):
            raise ValueError(f"Option `{name}` must be one of {list(values)}, got "
                             f"{plain(value)}.")
        return value
    if types is not None:
        if types is int and isinstance(value, np.integer):
            value = int(value)
        if types is float and isinstance(value, (int, np.integer, np.floating)) and (
                not isinstance(value, bool)):
            value = float(value)
        if not isinstance(value, types) or (types in (int, float) and isinstance(value, bool)):
            want = types.__name__ if isinstance(types, type) else (
                " or ".join(t.__name__ for t in types))
            raise TypeError(f"Option `{name}` must be of type {want}, got "
                            f"{type(value).__name__}.")
    if spec.get("check_valid") is not None:
        spec["check_valid"](name, value)
    lower, upper = spec.get("lower"), spec.get("upper")
    if (lower is not None and value < lower) or (upper is not None and value > upper):
        raise ValueError(f"Option `{name}` must lie in [{lower}, {upper}], got {plain(value)}.")
    return value


def _optimizer_specs():
    decl = _Declarations()
    declare_driver_options(decl)
    return {k: v for k, v in decl.specs.items() if k not in DRIVER_ONLY}


def optimizer_options(**options):
    """Return every option of the ask/tell optimizer, checked, with the driver's defaults.

    Parameters
    ----------
    **options
        Options by name: those of :func:`declare_driver_options` less :data:`DRIVER_ONLY`.

    Returns
    -------
    dict
        Every such option, the given value or its default.

    Raises
    ------
    TypeError, ValueError
        For an unknown option or a value its declaration does not allow (the message names
        the option).

    Examples
    --------
    >>> opts = optimizer_options(batch_size=2)
    >>> opts["batch_size"], opts["max_evaluations"], "final_state" in opts
    (2, 100, False)
    >>> optimizer_options(batch_size=0)
    Traceback (most recent call last):
    ...
    ValueError: Option `batch_size` must lie in [1, None], got 0.
    """
    specs = _optimizer_specs()
    for name in options:
        if name not in specs:
            hint = " (an option of SurrogateDriver only)" if name in DRIVER_ONLY else ""
            raise TypeError(f"Unknown option `{name}`{hint}; the options are "
                            f"{sorted(specs)}.")
    return {name: _check(name, options.get(name, spec["default"]), spec)
            for name, spec in specs.items()}


def declare_driver_options(opt):
    """Declare every option of the surrogate driver on an OpenMDAO options dictionary.

    Parameters
    ----------
    opt : openmdao.utils.options_dictionary.OptionsDictionary
        The driver's ``options``.

    Examples
    --------
    >>> from openmdao.utils.options_dictionary import OptionsDictionary
    >>> opts = OptionsDictionary()
    >>> declare_driver_options(opts)
    >>> opts["max_evaluations"], opts["batch_size"], opts["surrogate"]
    (100, 4, 'KRG')
    """
    opt.declare("n_initial", default=None, types=int, allow_none=True, lower=0,
                desc="Size of the initial Latin hypercube; default 10 per design variable "
                     "(0 when prior_samples are given).")
    opt.declare("doe_criterion", default="ese",
                values=("ese", "maximin", "center", "centermaximin", "correlation"),
                desc="SMT LHS criterion of the initial design.")
    opt.declare("initial_cases", default=None, types=list, allow_none=True,
                desc="User initial design instead of the LHS: a list of dicts "
                     "{design variable: unscaled value}.")
    opt.declare("max_evaluations", default=100, types=int, lower=1,
                desc="Budget of model evaluations, restarted cases included.")
    opt.declare("batch_size", default=4, types=int, lower=1,
                desc="Number of points added per infill cycle.")
    opt.declare("max_cycles", default=None, types=int, allow_none=True, lower=0,
                desc="Largest number of infill cycles (None: until the budget).")
    opt.declare("ei_tol", default=1e-6, types=float, lower=0.0,
                desc="Converged when the largest EI is below ei_tol times the range of "
                     "the sampled objective for n_converged consecutive cycles.")
    opt.declare("n_converged", default=2, types=int, lower=1,
                desc="Consecutive cycles below ei_tol needed to stop.")
    opt.declare("surrogate", default="KRG", values=("KRG", "KPLS"),
                desc="SMT kriging model; KPLS for many design variables.")
    opt.declare("n_comp", default=4, types=int, lower=1, desc="PLS components of KPLS.")
    opt.declare("n_start", default=2, types=int, lower=1,
                desc="Multistarts of the kriging hyperparameter optimization.")
    opt.declare("corr", default="squar_exp",
                values=("squar_exp", "abs_exp", "matern32", "matern52", "pow_exp"),
                desc="Kriging correlation function.")
    opt.declare("constraint_mode", default="mean", values=("mean", "pof"),
                desc="Infill constraints on the predicted values ('mean'), or EI times "
                     "the probability of feasibility with PoF >= pof_min ('pof').")
    opt.declare("pof_min", default=0.1, types=float, lower=0.0, upper=1.0,
                desc="Smallest probability of feasibility of an infill point ('pof').")
    opt.declare("equality_tol", default=1e-4, types=float, lower=0.0,
                desc="Half-width of the feasible band of equality constraints (scaled).")
    opt.declare("ref_point", default=None, types=(list, tuple, np.ndarray), allow_none=True,
                desc="Reference point of the hypervolume for 2 or 3 objectives (unscaled, one "
                     "value per objective); default: from the samples at the first infill "
                     "cycle, the worst feasible value of each objective plus 10 % of its "
                     "range.")
    opt.declare("batch_method", default="believer", values=("believer", "front"),
                desc="Points 2.. of a batch: 'believer' takes the points already chosen as "
                     "known at their predicted values (kriging believer) and adds, for one "
                     "objective, the least predicted objective among the points the batch "
                     "does not explain, for several the largest believed EHVI; 'front' "
                     "spreads the batch along the infill front.")
    opt.declare("believer_std_ratio", default=0.3, types=float, lower=0.0, upper=1.0,
                desc="One objective, 'believer': a batch point keeps at least this fraction "
                     "of its predictive standard deviation once the other points are known.")
    opt.declare("infill_pop_size", default=100, types=int, lower=4,
                desc="NSGA-II population of the infill search.")
    opt.declare("infill_generations", default=100, types=int, lower=0,
                desc="NSGA-II generations of the infill search.")
    opt.declare("infill_polish", default=5, types=int, lower=0,
                desc="One objective: the first batch point is the least predicted objective "
                     "polished by SLSQP (bounds and constraint boundaries reached exactly), "
                     "the second the largest log EI polished from this many members of the "
                     "NSGA-II population; 0 takes NSGA-II's points as they are.")
    opt.declare("polish_after", default=0.5, types=float, lower=0.0, upper=1.0,
                desc="Fraction of the infill budget (max_evaluations less the initial "
                     "design) after which the infill points are polished (infill_polish): "
                     "NSGA-II's points explore first, the polish converges the end.")
    opt.declare("warm_start", default=True, types=bool,
                desc="Start each cycle's kriging hyperparameter fit from the last cycle's "
                     "optimum (SMT's theta0) as well as from its random starts.")
    opt.declare("theta_growth", default=0.1, types=float, lower=0.0,
                desc="Keep the kriging hyperparameters of the last optimized fit (the models "
                     "are refitted to all samples with them) until the successful samples "
                     "have grown by this fraction; 0 optimizes them every cycle.")
    opt.declare("gradients", default=False, types=bool,
                desc="Also compute the model's total derivatives of the objectives and "
                     "constraints at every evaluated sample (one compute_totals, counted "
                     "apart from the evaluations: n_gradients) and at every prior sample "
                     "(one model run and compute_totals each, not in the budget); the models "
                     "are then fitted as gradient_model says.")
    opt.declare("gradient_model", default="gek", values=("gek", "none"),
                desc="With gradients: 'gek' fits omffd.opt.GradientKriging (values and "
                     "derivatives) to the objectives and constraints; 'none' records the "
                     "derivatives but fits the kriging of the values (surrogate).")
    opt.declare("gek_max_gradients", default=None, types=int, allow_none=True, lower=1,
                desc="With gradient_model='gek': fit the derivatives of at most this many "
                     "samples, those nearest the incumbent (unit cube), and the values of "
                     "all; None fits every derivative. Bounds the order of the GEK's "
                     "covariance (samples + this times the variables), hence its fit time.")
    opt.declare("gradient_polish", default=0.0, types=float, lower=0.0, upper=1.0,
                desc="One objective: once the evaluations left are at most this fraction of "
                     "the infill budget (max_evaluations less the initial design), or after "
                     "polish_stall cycles without improvement, run SLSQP on the model itself "
                     "(its values; bounds and constraints exact; the derivatives as "
                     "polish_derivatives says) from the best feasible sample, one sample per "
                     "point it asks, until it ends or the budget does (see "
                     "omffd.opt.polish_phase.PolishPhase); 0: never.")
    opt.declare("polish_derivatives", default="auto", values=("auto", "model", "kriging"),
                desc="Derivatives of the gradient polish: 'model' the model's total "
                     "derivatives (needs gradients), 'kriging' those of the kriging means of "
                     "the objective and constraints refitted after every polish sample (no "
                     "derivative of the model: omffd.opt.kriging_gradients), 'auto' the "
                     "model's with gradients, the kriging's without.")
    opt.declare("polish_method", default="slsqp", values=("slsqp", "trust_region"),
                desc="The gradient polish: 'slsqp' SLSQP on the model's values (derivatives "
                     "as polish_derivatives says), 'trust_region' steps that minimize the "
                     "kriging means within a box around the best sample that widens on "
                     "success and narrows on failure (no derivative of the model; see "
                     "omffd.opt.kriging_trust_polish.KrigingTrustPolish).")
    opt.declare("polish_delta", default=0.1, types=float, lower=1e-6, upper=1.0,
                desc="polish_method='trust_region': first half-width of the box (unit cube).")
    opt.declare("polish_neighbours", default=None, types=int, allow_none=True, lower=2,
                desc="Gradient polish on the kriging (polish_method='trust_region', or "
                     "polish_derivatives='kriging'): fit its models to this many samples "
                     "nearest the point (a local kriging, hyperparameters optimized at every "
                     "fit); None: to every sample, with the hyperparameters kept as "
                     "theta_growth says.")
    opt.declare("polish_stall", default=None, types=int, allow_none=True, lower=1,
                desc="With gradient_polish: also start the polish as soon as the best "
                     "feasible value has not improved over this many consecutive infill "
                     "cycles (None: only at the end of the budget).")
    opt.declare("failure_radius", default=0.05, types=float, lower=0.0,
                desc="Radius (unit cube of the design space) excluded around failures.")
    opt.declare("min_distance", default=1e-3, types=float, lower=0.0,
                desc="Smallest distance (unit cube) of a new point to existing samples.")
    opt.declare("feasibility_tol", default=1e-6, types=float, lower=0.0,
                desc="Constraint violation (scaled) accepted as feasible.")
    opt.declare("seed", default=None, types=int, allow_none=True,
                desc="Seed of the LHS, the kriging multistart, the infill search and the Sobol "
                     "analysis; None: unseeded, a seed is drawn from the operating system's "
                     "entropy for each run (reported as the result's seed).")
    opt.declare("restart_from", default=None, types=(str, list, tuple, os.PathLike),
                allow_none=True,
                desc="Recorder file(s) of earlier runs whose cases are reused, not re-run.")
    opt.declare("prior_samples", default=None, types=dict, allow_none=True,
                desc="Already evaluated samples (dict of unscaled x, f, c and success, "
                     "e.g. mapped from a coarser level); train the models, not counted "
                     "in the budget.")
    opt.declare("sobol_samples", default=512, types=int, lower=0,
                desc="Base sample of the final Sobol analysis of the objective model "
                     "(0: skip it).")
    opt.declare("final_state", default="restore", values=("restore", "run", "last"),
                desc="Model state at the end: 'restore' puts back the inputs and outputs "
                     "copied when the best design was evaluated (no new evaluation), 'run' "
                     "runs the model once more at the best design (not recorded, not in the "
                     "budget), 'last' leaves the last evaluation (no copies kept).")
    opt.declare("progress", default=True, values=(True, False, "always"),
                desc="tqdm progress bar: True shows it when stderr is a terminal, 'always' "
                     "also when it is not (e.g. a notebook), False never.")
    opt.declare("progress_label", default="", types=str,
                desc="Text in front of the progress bar and the log lines (e.g. the level "
                     "of a hierarchical run); default the driver's name.")
    opt.declare("believer_rule", default="mean", values=("mean", "ei"),
                desc="One objective, 'believer': points 2.. of a batch have the least "
                     "predicted objective keeping believer_std_ratio of their standard "
                     "deviation ('mean'), or the largest believed EI ('ei').")
    opt.declare("batch_floor", default=0.01, types=float, lower=0.0,
                desc="One objective, 'believer': smallest distance (unit cube) of points 2.. "
                     "of a batch to the other points of the batch (0: none, the rule before "
                     "2026-12-24; 0.05 the default until that night).")
    opt.declare("first_point", default="mean", values=("mean", "ei"),
                desc="One objective: the first point of each batch (the point of a batch of "
                     "one) is the least predicted objective ('mean') or the largest log EI "
                     "('ei', polished from infill_polish members of largest EI once "
                     "polish_after is reached, as egobox's points); with the polish and a "
                     "batch of two or more the other criterion gives the second point.")
    opt.declare("polish_margin", default=1.0, types=float, lower=0.0,
                desc="One objective, constraint_mode='mean': predicted standard deviations "
                     "that a polished infill point keeps inside each constraint's interval "
                     "(0: on the predicted boundary).")
    opt.declare("batch_schedule", default=None, types=(list, tuple), allow_none=True,
                check_valid=check_batch_schedule,
                desc="Batch sizes that change with the infill budget used: a list of pairs "
                     "[fraction, size], fractions increasing in [0, 1]; from that fraction "
                     "of the infill budget (max_evaluations less the initial design) on, "
                     "batches of that size (batch_size before the first); e.g. [[0.0, 1], "
                     "[0.25, 4]]: single points first. A third element 'mean' or 'ei' "
                     "sets first_point from that fraction on. None: batch_size and "
                     "first_point throughout.")
    opt.declare("trust_region", default=False, types=bool,
                desc="One objective: after cycles without a sufficient decrease of the best "
                     "feasible value, search a box around it that widens on success and "
                     "narrows on failure, then globally again (TREGO-like; see "
                     "omffd.opt.trust_region.TrustRegion).")


#: Names of the options of the ask/tell optimizer (every driver option less DRIVER_ONLY).
OPTIMIZER_OPTIONS = tuple(_optimizer_specs())
