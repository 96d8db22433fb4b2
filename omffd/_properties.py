"""Read-only attributes: a property that returns a stored value and cannot be set."""

__all__ = ["read_only"]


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
