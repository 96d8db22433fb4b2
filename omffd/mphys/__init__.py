"""omffd.mphys: the geometry as MPhys models expect it (pyGeo ``OM_DVGEOCOMP`` conventions).

- :class:`MPhysGeometry` -- ``x_<discipline>_in`` -> ``x_<discipline>0``, design variables
  and constraints added through ``nom_*`` methods;
- :class:`GeometryBuilder` -- the MPhys builder of it, for scenarios with a
  ``geometry_builder`` (MPhys 2 names ``x_<d>0_geometry_input/output``).

``pip install omffd[mphys]`` installs MPhys (and mpi4py, which MPhys's converters need) for
models built with :class:`mphys.Multipoint`; the component itself needs only OpenMDAO.
"""

import importlib

_LAZY = {"GeometryBuilder": "omffd.mphys.geometry_builder",
         "MPhysGeometry": "omffd.mphys.mphys_geometry"}

__all__ = sorted(_LAZY)


def __getattr__(name):
    """Import the public names on first use."""
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'omffd.mphys' has no attribute {name!r}")


def __dir__():
    """List the public names."""
    return __all__
