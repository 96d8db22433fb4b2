"""omffd.opt's own names (the package rule itself is tests/test_package.py)."""

import importlib

import omffd.opt


def test_nsga2_and_expected_improvement_are_functions_even_after_their_modules_are_imported():
    importlib.import_module("omffd.opt.infill")  # imports the NSGA-II and EI modules
    from omffd.opt import expected_improvement, nsga2
    from omffd.opt.acquisition import expected_improvement as ei_function
    from omffd.opt.genetic_algorithm import nsga2 as nsga2_function

    assert nsga2 is nsga2_function and expected_improvement is ei_function
    assert omffd.opt.nsga2 is nsga2_function
    assert omffd.opt.expected_improvement is ei_function


def test_the_driver_the_front_tools_and_submodules_are_reachable_from_the_package():
    assert {"SurrogateDriver", "SurrogateResult", "hypervolume", "pareto_infill_search",
            "expected_hypervolume_improvement", "nsga2", "NSGA2Result"} <= set(dir(omffd.opt))
    assert omffd.opt.hypervolume_indicator.hypervolume is omffd.opt.hypervolume
