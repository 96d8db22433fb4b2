"""omffd.om: OpenMDAO components and groups, thin wrappers over the deformation engine.

- :class:`PilotToLatticeComp` -- pilot displacements to lattice displacements (Eq. (32));
- :class:`LatticeToMeshComp` -- lattice displacements to deformed point sets (Eq. (3)),
  explicit sparse or matrix-free partials;
- :class:`GeometryConstraintComp` -- area, volume and thickness of the deformed geometry;
- :class:`GeometryComp` -- global reference-axis variables, several and nested lattices and
  constraint grids (:mod:`omffd.geometry`), with point sets as inputs;
- :class:`FFDGroup` -- the three assembled, for an FFD lattice or RBF centres (``space=``).

``RBFGroup`` was merged into :class:`FFDGroup`: ``FFDGroup(space=omffd.RBFSpace(...), ...)``.
"""

from omffd._lazy import lazy_namespace

__all__, _getattr, __dir__ = lazy_namespace(__name__, {
    "FFDGroup": "omffd.om.ffd_group",
    "GeometryComp": "omffd.om.geometry_comp",
    "GeometryConstraintComp": "omffd.om.geometry_constraint_comp",
    "LatticeToMeshComp": "omffd.om.lattice_to_mesh_comp",
    "PilotToLatticeComp": "omffd.om.pilot_to_lattice_comp",
})


_MOVED = ("omffd.om.RBFGroup was merged into FFDGroup: use "
          "FFDGroup(space=omffd.RBFSpace(centres), ...) (the option 'centres' is now 'space')")


class _RBFGroup:
    """Removed: ``RBFGroup`` was merged into :class:`FFDGroup` (``space=RBFSpace(...)``).

    ``from omffd.om import RBFGroup`` still works, so that old scripts reach the message:
    building one raises ``TypeError`` saying what to use instead.
    """

    def __new__(cls, *args, **kwargs):
        """Refuse, naming the replacement."""
        raise TypeError(_MOVED)


_RBFGroup.__name__ = _RBFGroup.__qualname__ = "RBFGroup"


def __getattr__(name):
    """Import the public names on first use; ``RBFGroup`` is the stub that says where it went.

    A module ``__getattr__`` that raised for it would lose the message on the usual
    ``from omffd.om import RBFGroup`` (Python turns it into "cannot import name").
    """
    if name == "RBFGroup":
        return _RBFGroup
    return _getattr(name)
