"""One entry point for every manipulation of the library, chosen by ``method``."""

from omffd._messages import plain
from omffd.manipulation.corotational import CorotationalManipulation
from omffd.manipulation.direct_manipulation import DirectManipulation

__all__ = ["MANIPULATION_METHODS", "make_manipulation"]

MANIPULATION_METHODS = ("physics", "linear", "corotational")


def make_manipulation(space, pilots, method="physics", **options):
    """Build the manipulation of ``method``: the one switch the components and the CLI use.

    Parameters
    ----------
    space : Space
        The deformation space (:class:`omffd.Lattice` or :class:`omffd.RBFSpace`).
    pilots : (q, dim) array_like
        Pilot points.
    method : {"physics", "linear", "corotational"}
        ``"physics"`` and ``"linear"``: :class:`omffd.DirectManipulation` (minimum energy,
        Eq. (32), or minimum norm, Eq. (18)); ``"corotational"``:
        :class:`omffd.manipulation.CorotationalManipulation` (minimum corotational energy:
        large rotations stay rigid; lattices only).
    **options
        ``energy``, ``poisson``, ``freeze``, ``fixed``, ``symmetry``, ``constraints``,
        ``pilot_mask``, ``regularization``, as for :class:`omffd.DirectManipulation`.

    Returns
    -------
    Manipulation

    Examples
    --------
    >>> import omffd
    >>> lat = omffd.Lattice.box([-0.5, -0.5], [1.5, 0.5], (8, 6))
    >>> make_manipulation(lat, [[0.0, 0.0], [1.0, 0.0]], "corotational").is_linear
    False
    """
    if not isinstance(method, str) or method not in MANIPULATION_METHODS:
        raise ValueError(f"method must be one of {MANIPULATION_METHODS}, got {plain(method)}")
    if method == "corotational":
        return CorotationalManipulation(space, pilots, **options)
    return DirectManipulation(space, pilots, method, **options)
