"""Lazy package namespaces: public names and subpackages imported on first access.

Every omffd package re-exports its public classes and functions this way: ``__all__`` lists
them, ``__getattr__`` imports the module that defines one when it is first used, and a
submodule (``omffd.manipulation.constraints``) is importable as an attribute without being
imported first.
"""

import importlib
import importlib.util

__all__ = ["lazy_namespace"]


def lazy_namespace(package, names, submodules=()):
    """Return ``(__all__, __getattr__, __dir__)`` for a package with lazy public names.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    names : dict
        Public name -> module defining it (absolute name).
    submodules : sequence of str
        Subpackages to list in ``dir()`` too (they are importable as attributes anyway).

    Returns
    -------
    all_ : list of str
        Sorted public names.
    getattr_ : callable
        The module ``__getattr__``.
    dir_ : callable
        The module ``__dir__``.

    Examples
    --------
    >>> all_, get, _ = lazy_namespace("omffd.lattice", {"Lattice": "omffd.lattice.lattice"})
    >>> all_, get("Lattice").__name__
    (['Lattice'], 'Lattice')
    """
    all_ = sorted(names)

    def __getattr__(name):
        """Import a public name (or a submodule) on first use."""
        if name in names:
            return getattr(importlib.import_module(names[name]), name)
        if not name.startswith("_") and importlib.util.find_spec(f"{package}.{name}"):
            return importlib.import_module(f"{package}.{name}")
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__():
        """List the public names (and the subpackages)."""
        return list(all_) + sorted(submodules)

    return all_, __getattr__, __dir__
