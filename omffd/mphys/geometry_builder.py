"""MPhys builder of the geometry, for scenarios that take a ``geometry_builder``."""

from omffd.mphys.mphys_geometry import MPhysGeometry

__all__ = ["GeometryBuilder"]


class GeometryBuilder:
    """Build :class:`MPhysGeometry` components for MPhys scenarios.

    It has the methods of ``mphys.core.Builder`` that scenarios call on a geometry builder
    (``initialize``, ``get_mesh_coordinate_subsystem``, ``get_ndof``), without importing
    MPhys.

    MPhys 2 scenarios inside a ``MultipointParallel`` group take a ``geometry_builder``: each
    scenario then adds the builder's mesh-coordinate subsystem as ``geometry`` between the
    solver's mesh (``x_<d>0_geometry_input``) and its coordinates
    (``x_<d>0_geometry_output``), and promotes its tagged variables. This builder returns an
    :class:`MPhysGeometry` with that naming, tagged variables (design variables
    ``mphys_input``, constraints ``mphys_result``), and ``configure(component)`` called at the
    end of its setup to add the lattices, variables and constraints with the ``nom_*``
    methods.

    Parameters
    ----------
    configure : callable
        ``configure(component)``, the same for every scenario.
    disciplines : sequence of str
        Disciplines whose coordinates pass through the geometry (default ``("aero",)``).
    """

    def __init__(self, configure, disciplines=("aero",)):
        if not callable(configure):
            raise TypeError("configure must be callable(component)")
        self.configure = configure
        self.disciplines = tuple(disciplines)
        self.comm = None

    def initialize(self, comm):
        """Keep the communicator (the geometry is serial).

        Parameters
        ----------
        comm : MPI communicator
            The one MPhys gives the builders.
        """
        self.comm = comm

    def get_mesh_coordinate_subsystem(self, scenario_name=None):
        """Return a new :class:`MPhysGeometry` for a scenario.

        Parameters
        ----------
        scenario_name : str, optional
            The scenario's name (every scenario gets the same configuration).

        Returns
        -------
        MPhysGeometry
        """
        def setup(comp):
            for d in self.disciplines:
                comp.nom_add_discipline_coords(d)
            self.configure(comp)

        return MPhysGeometry(configure=setup, naming="mphys", tagged=True)

    def get_ndof(self):
        """Return the number of coordinates per node.

        Returns
        -------
        int
            3: coordinates are 3-D.
        """
        return 3
