import numpy as np
import pytest

from omffd.mesh.airfoil_mesh import airfoil_omesh
from omffd.mesh.quality import quality_ratios, structured_quality
from omffd.mesh.sphere import sphere_shell
from omffd.mesh.spring import SpringAnalogy
from omffd.mesh.spring_stiffness import torsion_gradients


@pytest.fixture(scope="module")
def omesh():
    return airfoil_omesh(ni=41, nj=13, radius=5.0, first_spacing=0.01)


def wall_and_far(mesh):
    mask = np.zeros(mesh.shape[:2], bool)
    mask[:, 0] = mask[:, -1] = True
    return mask


def rotation_about_te(mesh, le_shift=0.2):
    """Wall displacement rotating the airfoil about its trailing edge, LE up by ~le_shift."""
    th = -2.0 * np.arcsin(le_shift / 2.0)
    rot = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    te = np.array([1.0, 0.0])
    disp = np.zeros_like(mesh)
    disp[:, 0] = (mesh[:, 0] - te) @ rot.T + te - mesh[:, 0]
    return disp


@pytest.mark.parametrize("method", ["jacobi", "cg", "direct"])
def test_zero_boundary_displacement_leaves_mesh_unchanged(omesh, method):
    spring = SpringAnalogy.from_grid(omesh)
    res = spring.deform_grid(wall_and_far(omesh), np.zeros_like(omesh), method=method)
    np.testing.assert_array_equal(res.points, omesh)
    assert res.converged and res.iterations == 0


@pytest.mark.parametrize("tension", ["isotropic", "axial"])
@pytest.mark.parametrize("method", ["jacobi", "cg"])
def test_rigid_translation_of_all_boundaries_translates_the_mesh(omesh, tension, method):
    spring = SpringAnalogy.from_grid(omesh, tension=tension)
    shift = np.broadcast_to([0.3, -0.2], omesh.shape)
    res = spring.deform_grid(wall_and_far(omesh), shift, method=method, tol=1e-12)
    assert res.converged
    np.testing.assert_allclose(res.points, omesh + shift, atol=1e-8)


def test_axial_springs_reproduce_an_infinitesimal_rotation(omesh):
    # u = W x with W antisymmetric stretches no edge and turns no angle to first order
    spring = SpringAnalogy.from_grid(omesh, tension="axial")
    w = 1e-3 * np.array([[0.0, -1.0], [1.0, 0.0]])
    u = omesh @ w.T
    res = spring.deform_grid(wall_and_far(omesh), u, method="direct")
    np.testing.assert_allclose(res.displacement, u, atol=1e-12)


def test_jacobi_cg_and_direct_agree_and_prescribed_nodes_are_exact(omesh):
    spring = SpringAnalogy.from_grid(omesh)
    disp = rotation_about_te(omesh)
    mask = wall_and_far(omesh)
    ref = spring.deform_grid(mask, disp, method="direct")
    for method in ("jacobi", "cg"):
        res = spring.deform_grid(mask, disp, method=method, tol=1e-10)
        assert res.converged and res.iterations > 0 and res.residual <= 1e-10
        np.testing.assert_allclose(res.points, ref.points, atol=1e-7)
    np.testing.assert_allclose(ref.points[:, 0], omesh[:, 0] + disp[:, 0], atol=1e-15)
    np.testing.assert_array_equal(ref.points[:, -1], omesh[:, -1])
    np.testing.assert_array_equal(ref.points[0], ref.points[-1])       # seam stays closed


def test_rotated_airfoil_mesh_stays_valid_with_moderate_quality_loss(omesh):
    res = SpringAnalogy.from_grid(omesh).deform_grid(
        wall_and_far(omesh), rotation_about_te(omesh), method="direct")
    assert structured_quality(res.points).n_inverted == 0
    ratios = quality_ratios(omesh, res.points, periodic_i=True)
    assert 1.0 < ratios["smt"] < 1.1
    assert 1.0 < ratios["ort"] < 2.0


def test_torsion_keeps_cells_valid_where_tension_alone_folds_them():
    mesh = airfoil_omesh(ni=101, nj=31)
    disp = rotation_about_te(mesh)
    mask = wall_and_far(mesh)
    tension_only = SpringAnalogy.from_grid(mesh, torsion=0.0).deform_grid(mask, disp,
                                                                         method="direct")
    with_torsion = SpringAnalogy.from_grid(mesh).deform_grid(mask, disp, method="direct")
    assert structured_quality(tension_only.points).n_inverted > 0
    assert structured_quality(with_torsion.points).n_inverted == 0


def test_deformation_does_not_depend_on_the_units(omesh):
    disp = rotation_about_te(omesh)
    mask = wall_and_far(omesh)
    res1 = SpringAnalogy.from_grid(omesh).deform_grid(mask, disp, method="direct")
    res2 = SpringAnalogy.from_grid(1000.0 * omesh).deform_grid(mask, 1000.0 * disp,
                                                              method="direct")
    np.testing.assert_allclose(res2.points, 1000.0 * res1.points, rtol=1e-9, atol=1e-9)


def test_load_steps_rebuild_springs_and_converge_to_linear_for_small_motion(omesh):
    disp = 1e-4 * rotation_about_te(omesh)
    mask = wall_and_far(omesh)
    spring = SpringAnalogy.from_grid(omesh)
    one = spring.deform_grid(mask, disp, method="direct")
    five = spring.deform_grid(mask, disp, method="direct", steps=5)
    np.testing.assert_allclose(five.displacement, one.displacement, atol=1e-9)
    big = spring.deform_grid(mask, 2.0 * rotation_about_te(omesh), method="cg", steps=4)
    assert big.converged
    np.testing.assert_allclose(big.points[:, 0], omesh[:, 0] + 2.0 * rotation_about_te(omesh)[:, 0],
                               atol=1e-14)


def test_tetrahedral_shell_moves_with_its_sphere():
    pts, tet, surf = sphere_shell(1, 1.0, 4.0, 4)
    n_inner = surf.max() + 1
    outer = np.flatnonzero(np.linalg.norm(pts, axis=1) > 3.999)
    fixed = np.concatenate([np.arange(n_inner), outer])
    disp = np.zeros((fixed.size, 3))
    disp[:n_inner] = [0.3, 0.0, 0.1]
    spring = SpringAnalogy(pts, tet, "tetra")
    res = spring.solve(fixed, disp, method="cg", tol=1e-10)
    ref = spring.solve(fixed, disp, method="direct")
    assert res.converged
    np.testing.assert_allclose(res.points, ref.points, atol=1e-7)
    from omffd.mesh.quality import cell_quality
    assert cell_quality(res.points, tet, "tetra").n_inverted == 0


def test_spring_input_errors(omesh):
    spring = SpringAnalogy.from_grid(omesh)
    mask = wall_and_far(omesh)
    zero = np.zeros_like(omesh)
    with pytest.raises(ValueError, match="method must be one of"):
        spring.deform_grid(mask, zero, method="gauss")
    with pytest.raises(ValueError, match=r"relaxation must lie in \(0, 2\)"):
        spring.deform_grid(mask, zero, relaxation=2.5)
    with pytest.raises(ValueError, match="steps must be a positive integer"):
        spring.deform_grid(mask, zero, steps=0)
    with pytest.raises(ValueError, match="boundary_mask must have shape"):
        spring.deform_grid(mask[:, :3], zero)
    with pytest.raises(ValueError, match="must not repeat"):
        spring.solve(np.array([0, 0]), np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"displacement must have shape \(2, 2\)"):
        spring.solve(np.array([0, 1]), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="torsion must be a finite weight"):
        SpringAnalogy.from_grid(omesh, torsion=-1.0)
    with pytest.raises(ValueError, match="tension must be one of"):
        SpringAnalogy.from_grid(omesh, tension="radial")
    with pytest.raises(ValueError, match="needs 2-D points"):
        SpringAnalogy(np.zeros((4, 3)), [[0, 1, 2, 3]], "quad")


def test_plain_jacobi_divergence_is_reported(omesh):
    spring = SpringAnalogy.from_grid(omesh, torsion=10.0)
    with pytest.raises(FloatingPointError, match="lower the relaxation factor"):
        spring.deform_grid(wall_and_far(omesh), rotation_about_te(omesh), relaxation=1.9)


def test_cmesh_wake_cut_stays_closed():
    from omffd.mesh.airfoil_mesh import airfoil_cmesh

    mesh = airfoil_cmesh(n_airfoil=41, n_wake=8, nj=13, radius=5.0, wake_length=5.0,
                         first_spacing=0.01)
    n_wake, n_air = 8, 41
    mask = np.zeros(mesh.shape[:2], bool)
    mask[:, -1] = mask[0] = mask[-1] = True           # far field and outlet held
    mask[n_wake:n_wake + n_air, 0] = True              # airfoil moves, the wake cut is free
    disp = np.zeros_like(mesh)
    disp[n_wake:n_wake + n_air, 0] = rotation_about_te(mesh[n_wake:n_wake + n_air], 0.1)[:, 0]
    spring = SpringAnalogy.from_grid(mesh)
    assert len(spring.points) == mesh.shape[0] * mesh.shape[1] - (n_wake + 1)
    res = spring.deform_grid(mask, disp, method="direct")
    np.testing.assert_array_equal(res.points[: n_wake + 1, 0], res.points[::-1][: n_wake + 1, 0])
    assert np.abs(res.points[1:n_wake, 0] - mesh[1:n_wake, 0]).max() > 1e-4   # the cut moved
    assert structured_quality(res.points).n_inverted == 0


@pytest.mark.parametrize("cell_type", ["triangle", "quad", "tetra", "hexahedron"])
def test_torsion_gradients_match_finite_differences(cell_type):
    rng = np.random.default_rng(7)
    if cell_type == "triangle":
        pts, cells = np.array([[0, 0], [1, 0.1], [0.3, 0.9]]), [[0, 1, 2]]
    elif cell_type == "quad":
        pts, cells = np.array([[0, 0], [1, 0.1], [1.2, 1], [0.1, 0.8]]), [[0, 1, 2, 3]]
    elif cell_type == "tetra":
        pts, cells = np.array([[0, 0, 0], [1, 0, 0.1], [0.2, 1, 0], [0.1, 0.2, 1]]), [[0, 1, 2, 3]]
    else:
        pts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                        [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)
        pts, cells = pts + 0.1 * rng.standard_normal(pts.shape), [list(range(8))]
    pts = np.asarray(pts, float)
    spring = SpringAnalogy(pts, cells, cell_type)
    g, _ = torsion_gradients(pts, spring.corners, spring.torsion * spring.reference_length,
                             spring.torsion_power)
    v, a, b = spring.corners.T

    def angles(x):
        ea, eb = x[a] - x[v], x[b] - x[v]
        cos = np.einsum("ij,ij->i", ea, eb)
        return np.arccos(cos / np.linalg.norm(ea, axis=1) / np.linalg.norm(eb, axis=1))

    dim = pts.shape[1]
    fd = np.zeros_like(g)
    h = 1e-6
    for node_slot, nodes in enumerate((v, a, b)):
        for d in range(dim):
            for c in range(len(v)):
                xp, xm = pts.copy(), pts.copy()
                xp[nodes[c], d] += h
                xm[nodes[c], d] -= h
                fd[c, node_slot * dim + d] = (angles(xp)[c] - angles(xm)[c]) / (2 * h)
    np.testing.assert_allclose(g, fd, atol=1e-7)
    # the torsional stiffness does not resist rigid translations
    k = spring.stiffness()
    for d in range(dim):
        u = np.zeros((len(pts), dim))
        u[:, d] = 1.0
        np.testing.assert_allclose(k @ u.ravel(), 0.0, atol=1e-12)


def test_the_network_is_read_only():
    x, y = np.meshgrid(np.linspace(0, 1, 4), np.linspace(0, 1, 3), indexing="ij")
    spring = SpringAnalogy.from_grid(np.stack([x, y], axis=-1))
    k = spring.stiffness()
    for name in ("points", "edges", "corners", "torsion", "torsion_power", "tension",
                 "reference_length", "cell_type"):
        with pytest.raises(AttributeError, match=name):
            setattr(spring, name, None)
    for array in (spring.points, spring.edges, spring.corners):
        with pytest.raises(ValueError, match="read-only"):
            array[...] = 0
    assert (spring.stiffness() != k).nnz == 0
