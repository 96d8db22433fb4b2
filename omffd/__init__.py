"""omffd: physics-based direct-manipulation FFD and RBF deformation for OpenMDAO.

The core objects are :class:`omffd.Lattice` (a free-form deformation control lattice that
embeds points and gives their blending matrix, Eqs. (1)-(5) of the seed paper),
:class:`omffd.RBFSpace` (RBF centres doing the same, Eqs. (6)-(15)) -- the two kinds of
:class:`omffd.space.Space` -- and :class:`omffd.DirectManipulation` (pilot-point displacements
to control-point displacements, by the direct linear method, Eq. (18), or the physics-based
method, Eqs. (19)-(32)).

Every name and every subpackage (``omffd.lattice``, ``omffd.manipulation``, ``omffd.om``, ...)
is imported lazily, on first access, so that ``import omffd.opt`` does not pay for the
deformation engine, nor ``import omffd`` for OpenMDAO.
"""

from omffd._lazy import lazy_namespace

__version__ = "0.1.0"

__all__, __getattr__, __dir__ = lazy_namespace(__name__, {
    "CorotationalManipulation": "omffd.manipulation.corotational",
    "Damping": "omffd.lattice.damping",
    "DirectManipulation": "omffd.manipulation.direct_manipulation",
    "Embedding": "omffd.lattice.embedding",
    "EnergyDomain": "omffd.manipulation.energy",
    "Lattice": "omffd.lattice.lattice",
    "RBFSpace": "omffd.rbf.space",
    "Space": "omffd.space",
}, submodules=("aero", "basis", "cases", "cli", "data", "embedding", "geometry", "io",
               "lattice", "manipulation", "mesh", "mphys", "om", "opt", "parallel", "rbf",
               "space"))
__all__ = __all__ + ["__version__"]
