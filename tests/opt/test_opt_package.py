import importlib
import pkgutil

import omffd.opt


def test_public_names_never_equal_a_submodule_name():
    submodules = {m.name for m in pkgutil.iter_modules(omffd.opt.__path__)}
    assert not submodules & set(omffd.opt.__all__)
    assert "genetic_algorithm" in submodules and "acquisition" in submodules


def test_nsga2_and_expected_improvement_are_functions_even_after_their_modules_are_imported():
    importlib.import_module("omffd.opt.infill")  # imports the NSGA-II and EI modules
    from omffd.opt import expected_improvement, nsga2
    from omffd.opt.acquisition import expected_improvement as ei_function
    from omffd.opt.genetic_algorithm import nsga2 as nsga2_function

    assert nsga2 is nsga2_function and expected_improvement is ei_function
    assert omffd.opt.nsga2 is nsga2_function
    assert omffd.opt.expected_improvement is ei_function


def test_every_public_name_resolves_lazily_and_is_listed():
    for name in omffd.opt.__all__:
        obj = getattr(omffd.opt, name)
        assert getattr(obj, "__name__", name) == name
    assert dir(omffd.opt) == omffd.opt.__all__
    assert {"SurrogateDriver", "SurrogateResult", "nsga2", "NSGA2Result"} <= set(dir(omffd.opt))
