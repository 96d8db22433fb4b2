"""Read-only state: a property that returns a stored value and cannot be set, read-only arrays."""

__all__ = ["read_only", "read_only_sparse"]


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
