"""Read-only state: properties without setters, read-only arrays, options fixed at construction."""

import functools
import inspect

__all__ = ["FixedOptions", "read_only", "read_only_sparse"]


def read_only(name, doc):
    """Return a property reading ``self.<name>``, without a setter.

    Parameters
    ----------
    name : str
        Name of the stored attribute (usually private, ``"_shape"``).
    doc : str
        Docstring of the property (numpydoc: ``"type: description."``).

    Returns
    -------
    property
        Assigning to it raises ``AttributeError``.

    Examples
    --------
    >>> class Box:
    ...     size = read_only("_size", "float: Edge length.")
    ...     def __init__(self):
    ...         self._size = 2.0
    >>> Box().size
    2.0
    """
    def get(self):
        return getattr(self, name)

    get.__name__ = name.lstrip("_")
    return property(get, doc=doc)


def read_only_sparse(matrix):
    """Make the arrays of a scipy compressed sparse matrix read-only; return the matrix.

    For a matrix an object keeps and hands out (an embedding's blending matrix): writing
    ``matrix.data[...]`` then raises ``ValueError`` instead of changing the object's state.

    Parameters
    ----------
    matrix : scipy.sparse.csr_matrix or csc_matrix
        Modified in place (its ``data``, ``indices`` and ``indptr`` flags only).

    Returns
    -------
    scipy.sparse.csr_matrix or csc_matrix
        ``matrix``.
    """
    for array in (matrix.data, matrix.indices, matrix.indptr):
        array.setflags(write=False)
    return matrix


@functools.lru_cache(maxsize=None)
def _parameters(cls):
    """Names of the parameters of ``cls.__init__`` (of a class, never of an instance)."""
    return frozenset(p for p in inspect.signature(cls.__init__).parameters if p != "self")


class FixedOptions:
    """Refuse assigning an attribute named like a constructor argument after construction.

    The options of these objects are read once, when they are built: ``dm.freeze = "all"``
    or ``lat.knots = ...`` would create an attribute nothing reads. Such an assignment
    raises ``AttributeError`` saying so; other names (a user's own label, say) are not
    affected, and read-only properties refuse assignment themselves.

    Examples
    --------
    >>> class Net(FixedOptions):
    ...     def __init__(self, n=4):
    ...         self._n = n
    >>> net = Net()
    >>> net.n = 5
    Traceback (most recent call last):
    ...
    AttributeError: Net.n is fixed at construction (a new value would not be used): make a new Net
    >>> net.label = "mine"
    """

    __slots__ = ()

    def __setattr__(self, name, value):
        """Set an attribute, unless it is named like a constructor argument."""
        cls = type(self)
        if name in _parameters(cls):
            raise AttributeError(f"{cls.__name__}.{name} is fixed at construction (a new "
                                 f"value would not be used): make a new {cls.__name__}")
        super().__setattr__(name, value)
