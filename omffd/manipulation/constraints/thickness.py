"""Distance between two embedded points, e.g. a thickness at a spar (Sec. IV.F)."""

import numpy as np
import scipy.sparse as sp

from omffd._messages import plain
from omffd.manipulation.constraints.base import GeometricConstraint

__all__ = ["ThicknessConstraint"]


class ThicknessConstraint(GeometricConstraint):
    """Hold the distance ``|x_a - x_b|`` between two points of the object.

    Parameters
    ----------
    point_a, point_b : (dim,) array_like
        The two points (e.g. upper and lower surface at a spar location), distinct.
    target : float, optional
        Distance to hold (default: the original distance).
    """

    name = "ThicknessConstraint"

    def __init__(self, point_a, point_b, target=None):
        super().__init__(np.array([point_a, point_b], dtype=float), target)
        if np.linalg.norm(self.points[0] - self.points[1]) == 0:
            raise ValueError(f"{self.name}: point_a and point_b coincide")
        if self.target is not None and self.target <= 0:
            raise ValueError(f"{self.name}: target must be positive, got {plain(self.target)}")

    # sqrt(d . d), not np.linalg.norm, so that a complex step carries the derivative
    def _value(self, x):
        d = x[0] - x[1]
        return np.sqrt(d @ d)

    def _grad_x(self, x):
        d = x[0] - x[1]
        e = d / np.sqrt(d @ d)
        return np.stack([e, -e])

    def _hess_x(self, x):
        d = x[0] - x[1]
        t = np.sqrt(d @ d)
        e = d / t
        h = (np.eye(d.size) - np.outer(e, e)) / t
        return sp.csr_matrix(np.block([[h, -h], [-h, h]]))
