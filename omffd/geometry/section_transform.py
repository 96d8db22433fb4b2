"""Sections attached to a reference axis, moved by global variables, with exact Jacobians."""

import types

import numpy as np

from omffd._properties import FixedOptions, read_only
from omffd.geometry.custom_variable import CustomVariable
from omffd.geometry.global_variable import GlobalVariable
from omffd.geometry.reference_axis import ReferenceAxis

__all__ = ["SectionTransform"]


class SectionTransform(FixedOptions):
    """Points attached to a reference axis and moved section by section.

    Each point ``X`` is attached at its axis parameter ``s`` (closest point ``C(s)``) with
    offset ``r = X - C(s)``. With the global variables evaluated at ``s`` (twist ``theta``,
    chord factor ``sigma``, sweep ``a``, dihedral ``h``, stretch ``e``) its new position is,
    in this order,

    ``X' = C(s) + a e_c + h e_n + e ((C(s) - C(0)) . e_s) e_s
    + R_s(theta) (r + (sigma - 1) (I - e_s e_s^T) r) + sum_j f_j(v_j, X)``

    -- scale the section in its plane, rotate it about the span direction through its axis
    point, translate the axis point, then add the displacements of the user-defined variables
    ``f_j``. Each kind may appear once. :meth:`jacobian` gives the exact derivatives.

    Parameters
    ----------
    axis : ReferenceAxis
    points : (M, 3) array_like
        The points moved (lattice control points or pilot points); copied.
    params : (M,) array_like, optional
        Their axis parameters (default :meth:`ReferenceAxis.project`).

    Examples
    --------
    >>> from omffd.geometry import GlobalVariable, ReferenceAxis
    >>> axis = ReferenceAxis([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    >>> st = SectionTransform(axis, [[-0.25, 1.0, 0.0]])
    >>> st.add(GlobalVariable("twist", "twist"))
    >>> np.round(st.apply({"twist": [90.0]}), 12) + 0.0
    array([[0.  , 1.  , 0.25]])
    """

    def __init__(self, axis, points, params=None):
        if not isinstance(axis, ReferenceAxis):
            raise TypeError(f"axis must be a ReferenceAxis, got {type(axis).__name__}")
        x = np.array(points, dtype=float)
        if x.ndim != 2 or x.shape[1] != 3:
            raise ValueError(f"points must have shape (M, 3), got {np.shape(points)}")
        self._axis = axis
        self._points = x
        self._params = axis.project(x) if params is None else np.array(params, dtype=float)
        if self._params.shape != (x.shape[0],):
            raise ValueError(f"params must have shape ({x.shape[0]},), got {self._params.shape}")
        self._base = axis.evaluate(self._params)
        self._offset = x - self._base
        self._span_distance = (self._base - axis.root) @ axis.span
        self._variables = {}
        self._funcs = {}
        for array in (self._points, self._params, self._base, self._offset,
                      self._span_distance):
            array.setflags(write=False)

    axis = read_only("_axis", "ReferenceAxis: The axis the points are attached to.")
    points = read_only("_points", "(M, 3) ndarray: The points moved (read-only).")
    params = read_only("_params", "(M,) ndarray: Their axis parameters (read-only).")
    base = read_only("_base", "(M, 3) ndarray: Their axis points ``C(s)`` (read-only).")
    offset = read_only("_offset", "(M, 3) ndarray: Their offsets ``r = X - C(s)`` (read-only).")
    span_distance = read_only("_span_distance", "(M,) ndarray: ``(C(s) - C(0)) . e_s`` "
                                                "(read-only).")

    @property
    def variables(self):
        """Mapping: Variable name -> GlobalVariable or CustomVariable (add with :meth:`add`)."""
        return types.MappingProxyType(self._variables)

    def add(self, variable):
        """Add a :class:`GlobalVariable` or :class:`CustomVariable` (one of each kind).

        Parameters
        ----------
        variable : GlobalVariable or CustomVariable
            The variable; a second built-in variable of the same kind is refused.
        """
        if not isinstance(variable, (GlobalVariable, CustomVariable)):
            raise TypeError(f"variable must be a GlobalVariable or CustomVariable, got "
                            f"{type(variable).__name__}")
        if variable.name in self._variables:
            raise ValueError(f"a variable named {variable.name!r} already exists")
        if variable.kind != "custom":
            for other in self._variables.values():
                if other.kind == variable.kind:
                    raise ValueError(f"a {variable.kind} variable already acts on these "
                                     f"sections ({other.name!r}); give it more control values")
            self._funcs[variable.name] = variable.shape_functions(self._params)
        self._variables[variable.name] = variable

    def _fields(self, values):
        """Per-point values of each built-in kind, and the (checked) values by name."""
        vals = {}
        field = {"twist": 0.0, "chord": 1.0, "sweep": 0.0, "dihedral": 0.0, "stretch": 0.0}
        for name, var in self._variables.items():
            v = var.check(values[name]) if name in values else var.value
            vals[name] = v
            if var.kind != "custom":
                field[var.kind] = self._funcs[name] @ v
        return field, vals

    def _rotation(self, theta):
        """Rotation matrices about ``e_s`` by ``theta`` (radians) and their derivatives."""
        k = self._axis.span  # Rodrigues: R = cos (I - k k^T) + sin [k]x + k k^T
        gen = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]], dtype=float)
        ees = np.outer(k, k)
        c, s = np.cos(theta)[:, None, None], np.sin(theta)[:, None, None]
        rot = c * (np.eye(3) - ees) + s * gen + ees
        drot = -s * (np.eye(3) - ees) + c * gen
        return rot, drot

    def apply(self, values):
        """Return the new positions of the points, shape (M, 3).

        Parameters
        ----------
        values : dict
            name -> control values; missing names take the variable's current value.

        Returns
        -------
        (M, 3) ndarray
        """
        field, vals = self._fields(values)
        out, _ = self._evaluate(field, vals, jac=False)
        return out

    def _evaluate(self, field, vals, jac):
        ax = self._axis
        inplane = np.eye(3) - np.outer(ax.span, ax.span)
        r_plane = self._offset @ inplane
        scaled = self._offset + (np.asarray(field["chord"]) - 1.0)[..., None] * r_plane
        theta = np.deg2rad(np.broadcast_to(field["twist"], self._params.shape))
        rot, drot = self._rotation(theta)
        turned = np.einsum("mij,mj->mi", rot, scaled)
        shift = (np.multiply.outer(np.broadcast_to(field["sweep"], self._params.shape), ax.chord)
                 + np.multiply.outer(np.broadcast_to(field["dihedral"], self._params.shape),
                                     ax.normal)
                 + np.multiply.outer(np.broadcast_to(field["stretch"], self._params.shape)
                                     * self._span_distance, ax.span))
        out = self._base + shift + turned
        for name, var in self._variables.items():
            if var.kind == "custom":
                out = out + var.displacement(vals[name], self._points)
        if not jac:
            return out, None
        per_point = {
            "twist": np.deg2rad(1.0) * np.einsum("mij,mj->mi", drot, scaled),
            "chord": np.einsum("mij,mj->mi", rot, r_plane),
            "sweep": np.broadcast_to(ax.chord, out.shape),
            "dihedral": np.broadcast_to(ax.normal, out.shape),
            "stretch": np.multiply.outer(self._span_distance, ax.span),
        }
        jacs = {}
        for name, var in self._variables.items():
            if var.kind == "custom":
                j = var.jacobian(vals[name], self._points)
            else:
                j = per_point[var.kind][:, :, None] * self._funcs[name][:, None, :]
            jacs[name] = j.reshape(-1, var.size)
        return out, jacs

    def jacobian(self, values):
        """Return the exact derivatives of :meth:`apply` by variable.

        Parameters
        ----------
        values : dict
            name -> control values, as for :meth:`apply`.

        Returns
        -------
        dict
            Variable name -> (M*3, size) ndarray.
        """
        field, vals = self._fields(values)
        return self._evaluate(field, vals, jac=True)[1]

    def __repr__(self):
        """Return a short description."""
        return (f"SectionTransform(M={self._points.shape[0]}, "
                f"variables={list(self._variables)})")
