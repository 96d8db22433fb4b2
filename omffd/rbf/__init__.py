"""RBF deformation: Wendland C2 centres as a deformation space (Eqs. (6)-(15), (36)).

:class:`RBFSpace` plays the role of :class:`omffd.Lattice` for RBF centres (both are an
:class:`omffd.space.Space`): it embeds points (:class:`RBFEmbedding`, ``dx = b_rbf dP`` with
``b_rbf = A H``, Eq. (15)) and provides the gradient Grams of the elastic energy, so that
:class:`omffd.DirectManipulation` works on it.
"""

from omffd._lazy import lazy_namespace

__all__, __getattr__, __dir__ = lazy_namespace(__name__, {
    "KernelRows": "omffd.rbf.evaluation",
    "RBFEmbedding": "omffd.rbf.embedding",
    "RBFSpace": "omffd.rbf.space",
    "SUPPORT_VALUE": "omffd.rbf.kernel",
    "kernel_rows": "omffd.rbf.evaluation",
    "support_fraction": "omffd.rbf.kernel",
    "support_radii": "omffd.rbf.kernel",
    "wendland_c2": "omffd.rbf.kernel",
    "wendland_c2_derivative": "omffd.rbf.kernel",
    "wendland_c2_derivative_over_t": "omffd.rbf.kernel",
    "wendland_c2_second_derivative": "omffd.rbf.kernel",
})
