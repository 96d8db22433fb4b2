"""FFD lattices: box and curvilinear control nets, embedding, damping (Eqs. (1)-(5), (35)).

- :class:`Lattice` -- the control lattice (a :class:`omffd.space.Space`);
- :class:`Embedding` -- points embedded in it, with their blending matrix (Eq. (3));
- :class:`Damping` -- the border damping of Eq. (35).
"""

from omffd._lazy import lazy_namespace

__all__, __getattr__, __dir__ = lazy_namespace(__name__, {
    "Damping": "omffd.lattice.damping",
    "Embedding": "omffd.lattice.embedding",
    "Lattice": "omffd.lattice.lattice",
})
