"""Several and nested lattices, pilots composed with globals, point sets, exact derivatives."""

import numpy as np
import pytest

import omffd
from omffd.geometry import CustomVariable, Geometry, GlobalVariable, ReferenceAxis


def wing_lattice():
    return omffd.Lattice.box([-0.2, 0.0, -0.3], [1.2, 4.0, 0.3], (5, 5, 3))


def wing_pilots():
    y = np.array([0.0, 1.0, 2.4, 4.0])
    return np.array([[x, yy, z] for yy in y for x, z in ((0.0, 0.05), (0.6, 0.06), (0.6, -0.06))])


def make_geometry(global_mode="lattice", child=True, outside="fixed"):
    geo = Geometry(outside=outside)
    lat = wing_lattice()
    geo.add_lattice("wing", lat, pilots=wing_pilots(), global_mode=global_mode, freeze=["j-"],
                    regularization=1e-10)
    geo.add_reference_axis("wing", ReferenceAxis([[0.25, 0.0, 0.0], [0.25, 4.0, 0.0]]))
    geo.add_global_variable("wing", GlobalVariable("twist", "twist", 3))
    geo.add_global_variable("wing", GlobalVariable("sweep", "sweep", 2))
    geo.add_pilot_variable("shape", "wing", mask=np.tile([False, False, True], (12, 1)))
    geo.add_lattice("tail", omffd.Lattice.box([3.0, 0.0, -0.2], [4.0, 1.5, 0.4], (3, 3, 2)))
    geo.add_reference_axis("tail", ReferenceAxis.from_sections(geo.blocks["tail"].lattice, "j"))
    geo.add_global_variable("tail", GlobalVariable("tail_dihedral", "dihedral", 2))
    if child:
        geo.add_lattice("flap", omffd.Lattice.box([0.7, 1.0, -0.15], [1.1, 2.5, 0.15],
                                                  (4, 5, 4)), parent="wing",
                        pilots=[[0.9, 1.75, 0.0]], freeze="all")
        geo.add_pilot_variable("flap_pilot", "flap")
    return geo


def sample_points(n=400, seed=0):
    rng = np.random.default_rng(seed)
    pts = rng.uniform([-0.1, 0.05, -0.25], [1.1, 3.95, 0.25], (n, 3))
    tail = rng.uniform([3.05, 0.05, -0.15], [3.95, 1.45, 0.35], (n // 4, 3))
    far = np.array([[10.0, 0.0, 0.0], [-5.0, 2.0, 1.0]])
    return np.vstack([pts, tail, far])


VALUES = {"twist": [1.0, 2.0, -3.0], "sweep": [0.0, 0.4], "shape": np.linspace(-0.02, 0.03, 12),
          "tail_dihedral": [0.0, 0.2], "flap_pilot": [0.0, 0.01, -0.03]}


def test_each_point_belongs_to_the_innermost_lattice_and_outside_points_stay():
    geo = make_geometry()
    geo.add_points("pts", sample_points())
    ps = geo.point_sets["pts"]
    x = ps.points
    in_flap = np.all((x >= [0.7, 1.0, -0.15]) & (x <= [1.1, 2.5, 0.15]), axis=1)
    in_tail = (x[:, 0] >= 3.0) & (x[:, 0] <= 4.0)
    names = list(geo.blocks)
    assert np.all(ps.owner[in_flap] == names.index("flap"))
    assert np.all(ps.owner[in_tail] == names.index("tail"))
    assert np.all(ps.owner[-2:] == -1)
    geo.update(VALUES)
    np.testing.assert_array_equal(geo.coordinates("pts")[-2:], x[-2:])
    with pytest.raises(ValueError, match="2 of .* points lie in no lattice"):
        make_geometry(outside="error").add_points("pts", sample_points())


def test_lattice_mode_puts_pilots_on_top_of_the_globals():
    geo = make_geometry(child=False)
    geo.add_points("pilots", wing_pilots())
    geo.update({"twist": [0.0, 1.0, 2.0], "sweep": [0.0, 0.3]})
    moved = geo.coordinates("pilots")
    geo.update({"shape": np.full(12, 0.01)})
    on_top = geo.coordinates("pilots")
    free = wing_pilots()[:, 1] > 0  # root pilots sit on the frozen face
    np.testing.assert_allclose(on_top[free] - moved[free], [[0, 0, 0.01]] * int(free.sum()),
                               atol=1e-9)


def test_pilot_mode_twists_the_pilot_sections_exactly():
    geo = make_geometry(global_mode="pilots", child=False)
    geo.add_points("pilots", wing_pilots())
    geo.update({"twist": [0.0, 0.0, 2.0]})
    got = geo.coordinates("pilots")
    st = geo.blocks["wing"].transform
    np.testing.assert_allclose(got[3:], st.apply({"twist": [0.0, 0.0, 2.0]})[3:], atol=1e-9)


def test_affine_global_motion_is_reproduced_through_the_nested_lattice():
    geo = make_geometry()
    geo.add_points("pts", sample_points())
    geo.update({"sweep": [0.0, 0.4]})  # a shear: x += 0.1 y, affine
    x0 = geo.point_sets["pts"].points
    want = x0.copy()
    inside = geo.point_sets["pts"].owner == 0
    inside |= geo.point_sets["pts"].owner == 2  # the flap follows its parent
    want[inside, 0] += 0.1 * x0[inside, 1]
    np.testing.assert_allclose(geo.coordinates("pts"), want, atol=1e-12)


def test_child_variables_move_only_the_child_points():
    geo = make_geometry()
    geo.add_points("pts", sample_points())
    geo.update({"flap_pilot": [0.0, 0.0, 0.02]})
    dx = geo.coordinates("pts") - geo.point_sets["pts"].points
    child = geo.point_sets["pts"].owner == 2
    assert np.abs(dx[child]).max() > 1e-3
    assert np.abs(dx[~child]).max() == 0.0


@pytest.mark.parametrize("global_mode", ["lattice", "pilots"])
def test_jvp_and_vjp_are_the_derivative_and_its_transpose(global_mode):
    geo = make_geometry(global_mode)
    geo.add_points("pts", sample_points())
    geo.update(VALUES)
    rng = np.random.default_rng(1)
    dv = {k: rng.standard_normal(np.size(v)) for k, v in VALUES.items()}
    h = 1e-6
    up = {k: np.asarray(v, float) + h * dv[k] for k, v in VALUES.items()}
    dn = {k: np.asarray(v, float) - h * dv[k] for k, v in VALUES.items()}
    geo.update(up)
    xp = geo.coordinates("pts")
    geo.update(dn)
    xm = geo.coordinates("pts")
    geo.update(VALUES)
    jv = geo.jvp("pts", dv)
    np.testing.assert_allclose(jv, (xp - xm) / (2 * h), atol=1e-8)
    cot = rng.standard_normal(jv.shape)
    vj = geo.vjp("pts", cot)
    lhs = sum(float(vj[k] @ dv[k]) for k in dv)
    assert lhs == pytest.approx(float(np.sum(cot * jv)), rel=1e-12)
    dense = geo.point_jacobian("pts")
    np.testing.assert_allclose(sum(dense[k] @ dv[k] for k in dv).reshape(-1, 3), jv, atol=1e-12)


def test_deformation_gradient_matches_moving_the_undeformed_points():
    geo = make_geometry()
    pts = sample_points(60, seed=4)[:60]
    geo.add_points("pts", pts)
    geo.update(VALUES)
    grad = geo.deformation_gradient("pts")
    h = 1e-6
    for c in range(3):
        e = np.zeros(3)
        e[c] = h
        geo.add_points("pts", pts + e)
        xp = geo.coordinates("pts")
        geo.add_points("pts", pts - e)
        xm = geo.coordinates("pts")
        np.testing.assert_allclose(grad[:, :, c], (xp - xm) / (2 * h), atol=1e-7)


def test_custom_variable_adds_its_displacement():
    geo = Geometry()
    lat = wing_lattice()
    geo.add_lattice("wing", lat)
    geo.add_reference_axis("wing", ReferenceAxis.from_sections(lat, "j"))

    def lift(v, x):
        return np.outer(v[0] * x[:, 1], [0.0, 0.0, 1.0])

    def lift_jac(v, x):
        return np.outer(x[:, 1], [0.0, 0.0, 1.0])[:, :, None]

    geo.add_global_variable("wing", CustomVariable("lift", lift, lift_jac, 0.0))
    geo.add_points("p", [[0.5, 2.0, 0.0]])
    geo.update({"lift": [0.01]})
    # the control points rise by 0.01 y, which the B-spline lattice reproduces exactly
    np.testing.assert_allclose(geo.coordinates("p"), [[0.5, 2.0, 0.02]], atol=1e-12)


def test_geometry_errors_name_what_is_wrong():
    geo = make_geometry(child=False)
    with pytest.raises(TypeError, match="must be an omffd.Lattice, got list"):
        geo.add_lattice("x", [[0, 0, 0]])
    with pytest.raises(ValueError, match="must be a 3-D omffd.Lattice"):
        geo.add_lattice("x", omffd.Lattice.box([0, 0], [1, 1], 3))
    with pytest.raises(ValueError, match="parent 'nope' is not a lattice"):
        geo.add_lattice("x", wing_lattice(), parent="nope")
    with pytest.raises(ValueError, match="must lie inside its parent"):
        geo.add_lattice("x", omffd.Lattice.box([0, 0, 0], [5, 1, 1], 3), parent="wing")
    with pytest.raises(ValueError, match="already exists"):
        geo.add_pilot_variable("twist", "wing")
    with pytest.raises(ValueError, match="pilot 0 \\(z\\) is already in 'shape'"):
        geo.add_pilot_variable("more", "wing")
    with pytest.raises(ValueError, match="unknown variables"):
        geo.update({"bogus": 1.0})
    with pytest.raises(ValueError, match="'sweep' needs 2 finite values"):
        geo.update({"sweep": [1.0, np.nan]})
    with pytest.raises(ValueError, match="no reference axis"):
        g2 = Geometry()
        g2.add_lattice("a", wing_lattice())
        g2.add_global_variable("a", GlobalVariable("t", "twist"))
    geo.add_points("p", [[0.5, 1.0, 0.0]])
    with pytest.raises(ValueError, match="before the point sets and constraints"):
        geo.add_lattice("late", wing_lattice())
    with pytest.raises(ValueError, match="point set 'q' must have shape"):
        geo.add_points("q", [[0.5, 1.0]])
    with pytest.raises(ValueError, match="no point set named 'nope'"):
        geo.coordinates("nope")


def test_uniform_twist_and_chord_are_an_exact_similarity_of_every_embedded_point():
    geo = Geometry()
    lat = wing_lattice()
    geo.add_lattice("wing", lat)
    geo.add_reference_axis("wing", ReferenceAxis([[0.25, 0.0, 0.0], [0.25, 4.0, 0.0]]))
    geo.add_global_variable("wing", GlobalVariable("twist", "twist", 3))
    geo.add_global_variable("wing", GlobalVariable("chord", "chord", 2))
    pts = sample_points()[:400]
    geo.add_points("pts", pts)
    geo.update({"twist": [7.0] * 3, "chord": [1.3, 1.3]})
    t = np.deg2rad(7.0)
    rot = np.array([[np.cos(t), 0, np.sin(t)], [0, 1, 0], [-np.sin(t), 0, np.cos(t)]])
    r = (pts - [0.25, 0, 0]) * [1.3, 1.0, 1.3]
    want = r @ rot.T + [0.25, 0, 0]
    np.testing.assert_allclose(geo.coordinates("pts"), want, atol=1e-12)


@pytest.mark.parametrize("global_mode", ["lattice", "pilots"])
def test_results_do_not_depend_on_the_length_unit(global_mode):
    out = []
    for unit in (1.0, 1000.0):  # metres and millimetres
        geo = Geometry()
        lat = omffd.Lattice.box(np.array([-0.2, 0.0, -0.3]) * unit,
                                np.array([1.2, 4.0, 0.3]) * unit, (5, 5, 3))
        geo.add_lattice("wing", lat, pilots=wing_pilots() * unit, global_mode=global_mode,
                        freeze=["j-"], regularization=1e-10)
        geo.add_reference_axis("wing", ReferenceAxis(np.array([[0.25, 0, 0], [0.25, 4, 0]])
                                                     * unit))
        geo.add_global_variable("wing", GlobalVariable("twist", "twist", 3))
        geo.add_global_variable("wing", GlobalVariable("dihedral", "dihedral", 2))
        geo.add_pilot_variable("shape", "wing", mask=np.tile([False, False, True], (12, 1)))
        geo.add_points("pts", sample_points()[:300] * unit)
        geo.update({"twist": [0.0, 2.0, 5.0], "dihedral": np.array([0.0, 0.3]) * unit,
                    "shape": np.linspace(-0.02, 0.02, 12) * unit})
        out.append(geo.coordinates("pts") / unit)
    np.testing.assert_allclose(out[1], out[0], atol=1e-11)


def test_curvilinear_lattices_own_exactly_the_points_they_embed(wavy_net):
    geo = Geometry()
    net = wavy_net((5, 4, 4), [0.0, 0.0, 0.0], [2.0, 1.0, 1.5])
    lat = omffd.Lattice(net)
    geo.add_lattice("wavy", lat)
    pts = np.random.default_rng(5).uniform([-0.3, -0.3, -0.3], [2.3, 1.3, 1.8], (2000, 3))
    geo.add_points("pts", pts)
    inside = lat.embed(pts).inside
    np.testing.assert_array_equal(geo.point_sets["pts"].owner == 0, inside)
    assert 0 < inside.sum() < pts.shape[0]


def test_deformation_gradient_of_a_damped_lattice_matches_finite_differences():
    geo = Geometry()
    lat = omffd.Lattice.box([-0.2, 0.0, -0.3], [1.2, 4.0, 0.3], (5, 5, 3), damping=0.2)
    geo.add_lattice("wing", lat, pilots=wing_pilots()[3:9], regularization=1e-10)
    geo.add_pilot_variable("shape", "wing")
    pts = sample_points(60, seed=8)[:60]
    geo.add_points("pts", pts)
    geo.update({"shape": 0.02 * np.sin(np.arange(18.0))})
    grad = geo.deformation_gradient("pts")
    h = 1e-6
    for c in range(3):
        e = np.zeros(3)
        e[c] = h
        geo.add_points("pts", pts + e)
        xp = geo.coordinates("pts")
        geo.add_points("pts", pts - e)
        xm = geo.coordinates("pts")
        np.testing.assert_allclose(grad[:, :, c], (xp - xm) / (2 * h), atol=1e-7)


def test_control_point_variables_add_on_top_and_follow_into_children():
    geo = make_geometry()
    n = geo.add_control_variable("local", "wing", axis="z", indices=[12, 13])
    assert n == 2
    geo.add_points("pts", sample_points())
    geo.update({"twist": [0.0, 1.0, 0.0]})
    before = geo.lattice_displacements["wing"].copy()
    geo.update({"local": [0.01, -0.02]})
    after = geo.lattice_displacements["wing"]
    want = np.zeros_like(before)
    want[12, 2], want[13, 2] = 0.01, -0.02
    np.testing.assert_allclose(after - before, want, atol=1e-15)
    dv = {"local": np.array([1.0, 0.5])}
    jv = geo.jvp("pts", dv)
    h = 1e-6
    geo.update({"local": [0.01 + h, -0.02 + 0.5 * h]})
    xp = geo.coordinates("pts")
    geo.update({"local": [0.01 - h, -0.02 - 0.5 * h]})
    xm = geo.coordinates("pts")
    np.testing.assert_allclose(jv, (xp - xm) / (2 * h), atol=1e-9)
    with pytest.raises(ValueError, match="control point 12 \\(z\\) is already in 'local'"):
        geo.add_control_variable("again", "wing", indices=[12])


def test_a_child_lattice_does_not_change_its_parents_motion():
    """Child points move exactly as without the child (no jump at its border), plus its own."""
    vals = {"twist": [1.0, 2.0, -3.0], "sweep": [0.0, 0.4], "shape": np.full(12, 0.01)}
    pts = sample_points(4000)
    with_child, without = make_geometry(), make_geometry(child=False)
    for geo in (with_child, without):
        geo.add_points("pts", pts)
        geo.update(vals)
    np.testing.assert_allclose(with_child.coordinates("pts"), without.coordinates("pts"),
                               atol=1e-14)
    with_child.update({"flap_pilot": [0.0, 0.0, 0.01]})
    child = with_child.point_sets["pts"].owner == 2
    extra = with_child.coordinates("pts") - without.coordinates("pts")
    assert np.abs(extra[~child]).max() == 0.0 and np.abs(extra[child]).max() > 1e-3


def test_a_point_set_needs_the_parents_of_its_lattices():
    from omffd.geometry import PointSet

    geo = Geometry()
    geo.add_lattice("wing", omffd.Lattice.box([0, 0, 0], [2, 2, 2], (3, 3, 3)))
    geo.add_lattice("flap", omffd.Lattice.box([0.5, 0.5, 0.5], [1, 1, 1], (3, 3, 3)),
                    parent="wing")
    with pytest.raises(ValueError, match=r"lattice 'flap' has a parent \('wing'\) that is not"):
        PointSet([[0.7, 0.7, 0.7]], [geo.blocks["flap"]])
