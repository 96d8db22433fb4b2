"""A lattice's control net: the checks of the array, and Plot3D files of control nets.

:class:`omffd.Lattice` takes any non-inverted control net (Eqs. (1), (4) of the seed paper);
these functions check the array it is given and read or write it as a Plot3D grid, so that
lattices can be made in a grid generator and moved between tools.
"""

import numbers

import numpy as np

from omffd._messages import plain

__all__ = ["check_control_points", "check_params", "read_control_net", "write_control_net"]


def check_control_points(control_points):
    """Return the control net as a new float array, or raise naming the fault.

    Parameters
    ----------
    control_points : (n1, n2, 2) or (n1, n2, n3, 3) array_like
        The control net.

    Returns
    -------
    ndarray
        A copy.

    Raises
    ------
    TypeError
        If it is not numbers.
    ValueError
        For another shape, or a non-finite control point (its index is named).
    """
    try:
        cp = np.array(control_points, dtype=float)
    except (TypeError, ValueError):
        raise TypeError("control_points must be a numeric array of shape (n1, n2, 2) or "
                        f"(n1, n2, n3, 3), got {type(control_points).__name__}") from None
    if cp.ndim not in (3, 4) or cp.shape[-1] != cp.ndim - 1:
        raise ValueError("control_points must have shape (n1, n2, 2) or (n1, n2, n3, 3), "
                         f"got {np.shape(control_points)}")
    if not np.all(np.isfinite(cp)):
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(cp))[0][:-1])
        raise ValueError(f"control_points must be finite; control point {bad} is not")
    return cp


def check_params(params, dim):
    """Return parametric coordinates as a float (N, dim) array, or raise ValueError.

    Parameters
    ----------
    params : (N, dim) or (dim,) array_like
        Parametric coordinates (one point may be given as a vector).
    dim : int
        The lattice's dimension.

    Returns
    -------
    (N, dim) ndarray
    """
    params = np.atleast_2d(np.asarray(params, dtype=float))
    if params.ndim != 2 or params.shape[1] != dim:
        raise ValueError(f"params must have shape (N, {dim}), got {params.shape}")
    return params


def read_control_net(path, block=0):
    """Read the control net of block ``block`` of a Plot3D grid file.

    Parameters
    ----------
    path : str or path-like
        Plot3D file (ASCII or binary, see :func:`omffd.io.plot3d.read_plot3d`).
    block : int
        Block index.

    Returns
    -------
    (n1, n2[, n3], dim) ndarray
    """
    from omffd.io.plot3d import read_plot3d

    blocks = read_plot3d(path).blocks
    if isinstance(block, (bool, np.bool_)) or not isinstance(block, numbers.Integral):
        raise TypeError(f"block must be an int, got {plain(block)}")
    if not 0 <= block < len(blocks):
        raise ValueError(f"block must be in 0..{len(blocks) - 1} for {path}, got {block}")
    return blocks[block]


def write_control_net(path, control_points, binary=False):
    """Write a control net as a single-block Plot3D grid (atomically).

    Parameters
    ----------
    path : str or path-like
        Output file.
    control_points : (n1, n2[, n3], dim) ndarray
        The control net.
    binary : bool
        Unformatted (binary) instead of ASCII.
    """
    from omffd.io.plot3d import write_plot3d

    write_plot3d(path, [control_points], binary=binary)
