"""Plot3D grid files: :class:`Plot3DGrid`, :func:`read_plot3d` and :func:`write_plot3d`.

The format and the layouts omffd supports are described in :mod:`omffd.io.plot3d_grid`;
reading is in :mod:`omffd.io.plot3d_reader` and writing in :mod:`omffd.io.plot3d_writer`.
This module gathers the three names (as does :mod:`omffd.io`) for code that imports them
from ``omffd.io.plot3d``.

Examples
--------
>>> import numpy as np
>>> block = np.random.default_rng(0).random((4, 3, 2))
>>> path = "grid.xyz"
>>> write_plot3d(path, [block], binary=True)
>>> grid = read_plot3d(path)
>>> grid.dim, grid.precision, np.array_equal(grid.blocks[0], block)
(2, 'double', True)
"""

from omffd.io.plot3d_grid import Plot3DGrid
from omffd.io.plot3d_reader import read_plot3d
from omffd.io.plot3d_writer import write_plot3d

__all__ = ["Plot3DGrid", "read_plot3d", "write_plot3d"]
