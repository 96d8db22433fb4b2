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


def __getattr__(name):
    """Import the public names on first use; say where ``RBFGroup`` went."""
    if name == "RBFGroup":
        raise AttributeError("omffd.om.RBFGroup was merged into FFDGroup: use "
                             "FFDGroup(space=omffd.RBFSpace(centres), ...) (the option "
                             "'centres' is now 'space')")
    return _getattr(name)
