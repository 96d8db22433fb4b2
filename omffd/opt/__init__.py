"""Surrogate-based optimization: kriging + EI driver, NSGA-II, hierarchical levels (Sec. V).

The public names are imported lazily, so that ``from omffd.opt import nsga2`` does not import
OpenMDAO or SMT. No public name is also the name of a submodule: ``omffd.opt.nsga2`` is the
function, whatever was imported before (its module is :mod:`omffd.opt.genetic_algorithm`).

- :class:`~omffd.opt.surrogate_driver.SurrogateDriver`: the OpenMDAO driver (Fig. 18).
- :func:`~omffd.opt.genetic_algorithm.nsga2`: the multi-objective genetic algorithm.
- :class:`~omffd.opt.hierarchical.HierarchicalOptimization`: coarse-to-fine levels (Fig. 21).
- :func:`~omffd.opt.sobol.sobol_indices`: significance of design variables.
- :func:`~omffd.opt.acquisition.expected_improvement` and the other acquisition functions.
"""

import importlib

_LAZY = {
    "AnalyticComp": "omffd.opt.analytic_comp",
    "HierarchicalOptimization": "omffd.opt.hierarchical",
    "HierarchicalResult": "omffd.opt.hierarchical_result",
    "InfillResult": "omffd.opt.infill",
    "KrigingSurrogate": "omffd.opt.surrogate",
    "NSGA2Result": "omffd.opt.nsga2_result",
    "SampleSet": "omffd.opt.sample_set",
    "SobolIndices": "omffd.opt.sobol",
    "SurrogateDriver": "omffd.opt.surrogate_driver",
    "SurrogateResult": "omffd.opt.result",
    "constraint_violation": "omffd.opt.dominance",
    "crowding_distance": "omffd.opt.dominance",
    "expected_improvement": "omffd.opt.acquisition",
    "fast_non_dominated_sort": "omffd.opt.dominance",
    "hypervolume_2d": "omffd.opt.hypervolume",
    "infill_search": "omffd.opt.infill",
    "log_expected_improvement": "omffd.opt.acquisition",
    "log_probability_of_feasibility": "omffd.opt.acquisition",
    "non_dominated": "omffd.opt.dominance",
    "nsga2": "omffd.opt.genetic_algorithm",
    "pilot_point_mapping": "omffd.opt.hierarchical",
    "polynomial_mutation": "omffd.opt.variation",
    "probability_of_feasibility": "omffd.opt.acquisition",
    "sbx_crossover": "omffd.opt.variation",
    "select_by_significance": "omffd.opt.hierarchical",
    "sobol_indices": "omffd.opt.sobol",
}

__all__ = sorted(_LAZY)


def __getattr__(name):
    """Import the public names on first use."""
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'omffd.opt' has no attribute {name!r}")


def __dir__():
    """List the public names."""
    return __all__
