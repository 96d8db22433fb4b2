"""One infill cycle of the surrogate driver: fit the kriging models, choose the next batch.

:class:`InfillCycle` holds what does not change during a run (the layout of the design space
and the driver's options) and turns the current samples into kriging models -- one per
objective and one per scalar constraint, fitted on the successful samples -- and a batch of
new points: by :func:`omffd.opt.infill.infill_search` (predicted objective and EI, Sec. V.A of
the seed paper) for one objective, by :func:`omffd.opt.pareto_infill.pareto_infill_search`
(predicted objectives and EHVI) for two or three. Batch points after the first are chosen by
the kriging believer (option ``batch_method``).

When samples carry derivatives (the driver's option ``gradients``) and ``gradient_model`` is
``"gek"``, the objective(s) and the constraints are fitted by
:class:`~omffd.opt.gradient_kriging.GradientKriging`, which takes every derivative as an
observation, instead of SMT's ``KRG``/``KPLS``. Measured by ``benchmarks/bench_opt_gek.py``
(docs/opt.rst: 9 and 17 variables, 40 to 160 samples), it is the most accurate of the three
(GEK, SMT's GEKPLS, KRG without the derivatives) in every case, also with the samples in a
9-D subspace of 17 variables (the mapped coarse samples of a hierarchical run), which
GEKPLS's Taylor points and KRG cannot see along the other 8 directions; its price is the fit,
a covariance of order ``n (1 + n_var)``: 9-32 s per hyperparameter optimization at 160
samples and 17 variables against about 1 s for GEKPLS. The hyperparameters are therefore
warm-started and kept between cycles exactly as for KRG (``warm_start``, ``theta_growth``):
between two optimizations a cycle costs one factorization per response. On the fine wing
level (17 variables, 161 to 241 samples, ``gek_max_gradients=40``; load average 16-20) that
was 31-72 s per optimization and 0.6-4.6 s per cycle in between; ``gek_max_gradients``
bounds the order of the covariance (an uncapped GEK took up to 106 s per cycle on the
9-variable coarse level at 133 samples, against about 20 s with 40 derivatives).
"""

import time

import numpy as np

from omffd.opt.batch_schedule import fraction_reached, scheduled_batch
from omffd.opt.gradient_kriging import GradientKriging
from omffd.opt.infill import infill_search
from omffd.opt.pareto_infill import pareto_infill_search
from omffd.opt.sobol import sobol_indices
from omffd.opt.surrogate import KrigingSurrogate
from omffd.opt.trust_region import TrustRegion

__all__ = ["InfillCycle"]


class InfillCycle:
    """Fit the models to the samples and choose the next batch.

    Parameters
    ----------
    layout : DriverLayout
        Bounds and constraint intervals (scaled).
    options : OptionsDictionary
        The driver's options.

    Examples
    --------
    >>> import openmdao.api as om
    >>> from openmdao.utils.options_dictionary import OptionsDictionary
    >>> from omffd.opt.driver_layout import DriverLayout
    >>> from omffd.opt.driver_options import declare_driver_options
    >>> from omffd.opt.sample_set import SampleSet
    >>> prob = om.Problem(reports=False)
    >>> _ = prob.model.add_subsystem("c", om.ExecComp("f = sum(x**2)", x=np.zeros(2)),
    ...                              promotes=["*"])
    >>> prob.model.add_design_var("x", lower=0.0, upper=1.0)
    >>> prob.model.add_objective("f")
    >>> _ = prob.setup()
    >>> prob.final_setup()
    >>> opts = OptionsDictionary()
    >>> declare_driver_options(opts)
    >>> opts.update({"seed": 0, "batch_size": 2, "infill_pop_size": 8, "infill_generations": 4})
    >>> samples = SampleSet(2, 0)
    >>> for x in np.random.default_rng(0).random((8, 2)):
    ...     samples.add(x, np.sum(x**2), [], True, "evaluated", 0)
    >>> cycle = InfillCycle(DriverLayout(prob.driver), opts)
    >>> front, surrogate = cycle.run(samples, np.random.default_rng(1))
    >>> front.x.shape, sorted(cycle.timing)
    ((2, 2), ['fit_time', 'infill_time'])
    """

    def __init__(self, layout, options):
        self.layout, self.options = layout, options
        self._thetas = {}  # "f" / "c" -> hyperparameters of the last fit (warm start)
        self._n_optimized = {}  # "f" / "c" -> samples of the last hyperparameter optimization
        #: Seconds spent by the last :meth:`run` fitting the models and searching the batch.
        self.timing = {}

    def _fit(self, key, x, y, dy=None):
        """Fit a new model to (x, y[, dy]), warm-started from the last cycle's hyperparameters.

        With derivatives `dy` (some finite) and ``gradient_model="gek"``: a GradientKriging.
        """
        opts, n = self.options, x.shape[0]
        gek = (dy is not None and opts["gradient_model"] == "gek"
               and bool(np.any(np.isfinite(dy))))
        key = (key, "gek" if gek else "krg")
        theta0 = self._thetas.get(key)
        n_resp = 1 if y.ndim == 1 else y.shape[1]
        if theta0 is not None and len(theta0) != n_resp:
            theta0 = None
        keep = theta0 is not None and n < (1.0 + opts["theta_growth"]) * self._n_optimized[key]
        if not (keep or opts["warm_start"]):
            theta0 = None
        if gek:
            sur = GradientKriging(self.layout.lower, self.layout.upper, n_start=opts["n_start"],
                                  seed=opts["seed"])
            sur.fit(x, y, dy, theta0=theta0, optimize=not keep)
        else:
            sur = self.new_surrogate().fit(x, y, theta0=theta0, optimize=not keep)
        self._thetas[key] = sur.thetas
        if not keep:
            self._n_optimized[key] = n
        return sur

    def new_surrogate(self):
        """Return an unfitted kriging model configured by the driver's options.

        Returns
        -------
        KrigingSurrogate
            Not fitted yet.
        """
        opts, lay = self.options, self.layout
        return KrigingSurrogate(lay.lower, lay.upper, model=opts["surrogate"],
                                n_start=opts["n_start"], n_comp=opts["n_comp"],
                                corr=opts["corr"], seed=opts["seed"])

    def significance(self, samples, surrogate=None):
        """Return the Sobol indices of each objective's kriging mean.

        Parameters
        ----------
        samples : SampleSet
            The run's samples.
        surrogate : KrigingSurrogate, optional
            The objective models of the last cycle; fitted to the successful samples if None.

        Returns
        -------
        list of SobolIndices or None
            One per objective; None when ``sobol_samples`` is 0 or fewer than 3 samples
            succeeded.
        """
        opts, lay, s = self.options, self.layout, samples
        if not opts["sobol_samples"] or s.success.sum() < 3:
            return None
        sur = surrogate
        if sur is None:
            sur = self.new_surrogate().fit(s.x[s.success], s.f[s.success])
        return [sobol_indices(lambda x, j=j: sur.predict(x)[0][:, j], lay.lower, lay.upper,
                              n_base=opts["sobol_samples"], seed=opts["seed"],
                              names=lay.variable_names())
                for j in range(lay.n_obj)]

    def run(self, samples, rng, ref=None):
        """Fit the models and search the next batch.

        Parameters
        ----------
        samples : SampleSet
            All samples so far (scaled), at least 3 of them successful.
        rng : numpy.random.Generator
            Random generator of the search.
        ref : (n_obj,) ndarray, optional
            Reference point (scaled) of the hypervolume, for several objectives.

        Returns
        -------
        front : InfillResult or ParetoInfillResult
            The batch (``front.x``) and the front of the search.
        surrogate : KrigingSurrogate or GradientKriging
            The objective model(s) of this cycle.
        """
        s, lay = samples, self.layout
        ok = s.success
        t0 = time.perf_counter()
        df, dc = self._gradients(s)
        sur = self._fit("f", s.x[ok], s.f[ok], df)
        sur_c = self._fit("c", s.x[ok], s.c[ok], dc) if lay.n_con else None
        t1 = time.perf_counter()
        front = self._search(s, rng, ref, sur, sur_c)
        self.timing = {"fit_time": t1 - t0, "infill_time": time.perf_counter() - t1}
        return front, sur

    def _gradients(self, s):
        """Return the derivatives of the successful samples to fit (``(None, None)``: none).

        With ``gek_max_gradients``, only those of the samples nearest the incumbent.
        """
        opts, lay, ok = self.options, self.layout, s.success
        has = s.has_gradient[ok]
        if not has.any():
            return None, None
        df, dc = s.df[ok].copy(), s.dc[ok].copy()
        cap = opts["gek_max_gradients"]
        if cap is not None and has.sum() > cap:
            best = s.incumbent(lay.con_lower, lay.con_upper, opts["feasibility_tol"])
            u = (s.x[ok] - lay.lower) / (lay.upper - lay.lower)
            u_best = (s.x[best] - lay.lower) / (lay.upper - lay.lower)
            dist = np.where(has, np.linalg.norm(u - u_best, axis=1), np.inf)
            drop = np.argsort(dist, kind="stable")[cap:]
            df[drop], dc[drop] = np.nan, np.nan
        return df, dc

    def _search(self, s, rng, ref, sur, sur_c):
        """Search the next batch over the fitted models."""
        lay, opts, ok = self.layout, self.options, s.success
        empty = np.zeros((0, 0))
        last = []  # (x, prediction) of the last call

        def predict(x):
            # the believer's criterion predicts at x, then its believed prediction at the
            # same x again: the second call reuses the first (read-only arrays)
            if last and last[0][0].shape == x.shape and np.array_equal(last[0][0], x):
                return last[0][1]
            fm, fs = sur.predict(x)
            if sur_c is None:
                out = fm, fs, empty.reshape(x.shape[0], 0), empty.reshape(x.shape[0], 0)
            else:
                out = (fm, fs, *sur_c.predict(x))
            for a in out:
                a.flags.writeable = False
            last[:] = [(np.array(x), out)]
            return out

        viol = s.violation(lay.con_lower, lay.con_upper)
        feas = viol <= opts["feasibility_tol"]
        kwargs = dict(con_lower=lay.con_lower, con_upper=lay.con_upper,
                      constraint_mode=opts["constraint_mode"], pof_min=opts["pof_min"],
                      x_failed=s.x[~ok], failure_radius=opts["failure_radius"],
                      min_distance=opts["min_distance"], pop_size=opts["infill_pop_size"],
                      n_generations=opts["infill_generations"], seed=rng,
                      believe=self._believer(predict, sur, sur_c))
        if lay.n_obj == 1:
            f = s.f[:, 0]
            f_min = float(f[feas].min()) if feas.any() else float(f[np.argmin(viol)])
            order = np.lexsort((np.where(ok, f, np.inf), viol))[:10]

            def predict_one(x):
                fm, fs, cm, cs = predict(x)
                return fm[:, 0], fs[:, 0], cm, cs

            if kwargs["believe"] is not None:
                believe = kwargs["believe"]
                kwargs["believe"] = lambda xb: _first_column(believe(xb))
            return infill_search(predict_one, lay.lower, lay.upper, f_min, s.x,
                                 opts["batch_size"], initial_population=s.x[order],
                                 believer_std_ratio=opts["believer_std_ratio"],
                                 n_polish=opts["infill_polish"] if self._polish(s) else 0,
                                 believer_rule=opts["believer_rule"],
                                 batch_floor=opts["batch_floor"],
                                 search_box=TrustRegion().search_box(
                                     s.cycle, f, feas & ok, s.x, lay.lower, lay.upper)
                                 if opts["trust_region"] else None,
                                 predict_derivatives=_derivatives(sur, sur_c),
                                 first_point=opts["first_point"],
                                 polish_margin=opts["polish_margin"], **kwargs)
        pareto = s.pareto(lay.con_lower, lay.con_upper, opts["feasibility_tol"])
        seeds = pareto if pareto.size else np.argsort(viol)[:10]
        return pareto_infill_search(predict, lay.lower, lay.upper, s.f[pareto], ref, s.x,
                                    opts["batch_size"], initial_population=s.x[seeds],
                                    **kwargs)

    def _infill_used(self, s):
        """Return (infill evaluations so far, the infill budget) of the samples `s`."""
        initial = int(np.sum((s.cycle == 0) & (s.source != "prior")))
        return int(np.sum(s.cycle >= 1)), max(self.options["max_evaluations"] - initial, 1)

    def _polish(self, s):
        """Whether the infill budget used has reached ``polish_after`` (see the option)."""
        used, total = self._infill_used(s)
        return fraction_reached(used, self.options["polish_after"], total)

    def batch(self, samples):
        """Return the size of the next batch and its first point's criterion.

        ``batch_size`` and ``first_point``, or ``batch_schedule``'s.

        Parameters
        ----------
        samples : SampleSet
            The run's samples (their cycles tell the infill budget used).

        Returns
        -------
        size : int
        first_point : {"mean", "ei"}
        """
        opts = self.options
        return scheduled_batch(opts["batch_schedule"], opts["batch_size"], opts["first_point"],
                               *self._infill_used(samples))

    def _believer(self, predict, sur, sur_c):
        """Return ``believe(x_batch) -> predict_b`` (kriging believer), or None ('front')."""
        opts = self.options
        if opts["batch_method"] != "believer" or opts["batch_size"] == 1:
            return None
        pof = opts["constraint_mode"] == "pof" and sur_c is not None

        def believe(xb):
            def predict_b(x):
                fm, _, cm, cs = predict(x)
                cs = sur_c.conditioned_std(x, xb) if pof else cs
                return fm, sur.conditioned_std(x, xb), cm, cs

            return predict_b

        return believe


def _derivatives(sur, sur_c):
    """Return the exact ``predict_derivatives`` of one objective's models, or None.

    None unless every model has them (``has_derivatives``: ``KRG`` and ``KPLS`` predicted in
    NumPy, a fitted GEK); otherwise the polish takes forward differences.
    """
    models = [sur] + ([] if sur_c is None else [sur_c])
    if not all(isinstance(m, KrigingSurrogate) and m.has_derivatives for m in models):
        return None

    def predict_derivatives(x):
        fm, fs, dfm, dfs = sur.predict_derivatives(x)
        if sur_c is None:
            n, d = x.shape
            return (fm[:, 0], fs[:, 0], np.zeros((n, 0)), np.zeros((n, 0)), dfm[:, 0],
                    dfs[:, 0], np.zeros((n, 0, d)), np.zeros((n, 0, d)))
        cm, cs, dcm, dcs = sur_c.predict_derivatives(x)
        return fm[:, 0], fs[:, 0], cm, cs, dfm[:, 0], dfs[:, 0], dcm, dcs

    return predict_derivatives


def _first_column(predict_b):
    def predict_one(x):
        fm, fs, cm, cs = predict_b(x)
        return fm[:, 0], fs[:, 0], cm, cs

    return predict_one
