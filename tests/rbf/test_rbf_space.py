import numpy as np
import pytest
import scipy.sparse as sp

from omffd.rbf import RBFEmbedding, RBFSpace, wendland_c2


def grid(shape, lower, upper):
    axes = [np.linspace(lo, hi, k) for lo, hi, k in zip(lower, upper, shape)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(shape))


@pytest.fixture(params=[2, 3])
def space_and_points(request, rng):
    if request.param == 2:
        centres = grid((6, 5), [0.0, 0.0], [2.0, 1.0]) + 0.01 * rng.standard_normal((30, 2))
        points = rng.random((200, 2)) * [2.6, 1.6] - 0.3
    else:
        centres = grid((4, 4, 3), [0.0, 0.0, 0.0], [1.0, 1.0, 0.6])
        points = rng.random((150, 3)) * [1.4, 1.4, 1.0] - 0.2
    return RBFSpace(centres), points


def dense_kernel(space, points):
    d = np.linalg.norm(points[:, None, :] - space.control_points[None], axis=-1)
    return wendland_c2(d / space.radius[None, :])


def dense_blending(space, points):
    a = dense_kernel(space, points)
    if space.polynomial:
        a = np.hstack([np.ones((points.shape[0], 1)), points, a])
    return a @ space.H


def test_interpolation_at_the_centres_reproduces_the_centre_displacements(space_and_points,
                                                                          rng):
    space, _ = space_and_points
    dP = rng.standard_normal((space.n, space.dim))
    got = space.embed(space.control_points).displacement(dP)
    np.testing.assert_allclose(got, dP, atol=1e-12)


def test_side_conditions_of_eq9_hold(space_and_points, rng):
    space, _ = space_and_points
    _, beta = space.coefficients(rng.standard_normal((space.n, space.dim)))
    np.testing.assert_allclose(beta.sum(axis=0), 0.0, atol=1e-10)
    np.testing.assert_allclose(space.control_points.T @ beta, 0.0, atol=1e-10)


def test_sparse_kernel_and_products_match_a_dense_computation(space_and_points, rng):
    space, points = space_and_points
    emb = space.embed(points)
    np.testing.assert_allclose(emb.kernel_matrix.toarray(), dense_kernel(space, points),
                               atol=1e-14)
    b = dense_blending(space, points)
    np.testing.assert_allclose(emb.blending.toarray(), b, atol=1e-12)
    dP = rng.standard_normal((space.n, space.dim))
    np.testing.assert_allclose(emb.displacement(dP), b @ dP, atol=1e-12)
    v = rng.standard_normal((points.shape[0], 2))
    np.testing.assert_allclose(emb.rmatvec(v), b.T @ v, atol=1e-11)
    op = emb.operator
    np.testing.assert_allclose(op @ dP[:, 0], b @ dP[:, 0], atol=1e-12)
    np.testing.assert_allclose(op.rmatvec(v[:, 0]), b.T @ v[:, 0], atol=1e-11)


def test_affine_motion_of_the_centres_is_reproduced_everywhere_with_zero_beta(
        space_and_points, rng):
    space, points = space_and_points
    dim = space.dim
    grad = 0.1 * rng.standard_normal((dim, dim))
    shift = rng.standard_normal(dim)
    dP = shift + space.control_points @ grad.T
    gamma, beta = space.coefficients(dP)
    np.testing.assert_allclose(beta, 0.0, atol=1e-12)
    np.testing.assert_allclose(gamma[0], shift, atol=1e-12)
    far = np.vstack([points, 10.0 * points + 5.0])  # also far outside every support
    got = space.embed(far).displacement(dP)
    np.testing.assert_allclose(got, shift + far @ grad.T, atol=1e-10)


def test_blending_rows_sum_to_one_with_the_polynomial_term(space_and_points):
    space, points = space_and_points
    rows = np.asarray(space.embed(points).blending.sum(axis=1)).ravel()
    np.testing.assert_allclose(rows, 1.0, atol=1e-12)


def test_zero_displacement_is_the_identity(space_and_points):
    space, points = space_and_points
    emb = space.embed(points)
    np.testing.assert_array_equal(emb.deform(np.zeros((space.n, space.dim))), points)


def test_blending_gradient_matches_central_differences(space_and_points, rng):
    space, points = space_and_points
    pts = points[:20]
    grads = space.embed(pts).blending_gradient()
    assert len(grads) == space.dim and all(sp.issparse(g) for g in grads)
    h = 1e-6
    for k in range(space.dim):
        e = np.zeros(space.dim)
        e[k] = h
        fd = (dense_blending(space, pts + e) - dense_blending(space, pts - e)) / (2 * h)
        np.testing.assert_allclose(grads[k].toarray(), fd, atol=1e-6)


def test_gradient_grams_match_a_dense_computation(space_and_points, rng):
    space, points = space_and_points
    w = rng.random(points.shape[0])
    blocks = list(space.gradient_grams(points, w))
    assert len(blocks) == 1
    cols, gram = blocks[0]
    np.testing.assert_array_equal(cols, np.arange(space.n))
    g = np.stack([x.toarray() for x in space.embed(points).blending_gradient()], axis=-1)
    want = np.einsum("i,iak,ibl->akbl", w, g, g)
    assert gram.shape == (space.n, space.dim, space.n, space.dim)
    np.testing.assert_allclose(gram, want, atol=1e-9 * np.abs(want).max())


def test_without_polynomial_points_outside_every_support_stay_fixed(rng):
    centres = grid((5, 5), [0.0, 0.0], [1.0, 1.0])
    space = RBFSpace(centres, polynomial=False)
    assert space.n_poly == 0
    pts = np.array([[0.5, 0.5], [5.0, 5.0]])
    emb = space.embed(pts)
    np.testing.assert_array_equal(emb.inside, [True, False])
    assert emb.n_outside == 1
    dP = rng.standard_normal((25, 2))
    assert np.all(emb.displacement(dP)[1] == 0.0)
    _, params, inside = space.locate(pts)
    np.testing.assert_array_equal(params, pts)
    np.testing.assert_array_equal(inside, [True, False])
    with pytest.raises(ValueError, match="1 of 2 points lie outside the support"):
        space.embed(pts, outside="error")
    np.testing.assert_allclose(space.embed(centres).displacement(dP), dP, atol=1e-12)


def test_with_polynomial_every_point_is_inside():
    space = RBFSpace(grid((4, 4), [0.0, 0.0], [1.0, 1.0]))
    _, _, inside = space.locate([[100.0, -50.0]], outside="error")
    assert inside.all()


def test_user_radius_and_global_support(rng):
    centres = rng.random((20, 2))
    space = RBFSpace(centres, radius=0.7)
    np.testing.assert_allclose(space.radius, 0.7)
    assert space.support == "radius"
    space = RBFSpace(centres, radius=np.linspace(0.5, 0.9, 20))
    assert space.radius[-1] == 0.9
    glob = RBFSpace(centres, support="global")
    assert np.ptp(glob.radius) == 0.0
    m = dense_kernel(glob, centres)
    np.testing.assert_allclose(m, m.T, atol=1e-15)  # one radius: symmetric M


def test_result_does_not_depend_on_the_units(rng):
    centres = rng.random((25, 3))
    pts = rng.random((40, 3))
    dP = rng.standard_normal((25, 3))
    a = RBFSpace(centres).embed(pts).displacement(dP)
    b = RBFSpace(1000.0 * centres).embed(1000.0 * pts).displacement(1000.0 * dP)
    np.testing.assert_allclose(b, 1000.0 * a, rtol=1e-9, atol=1e-9)


def test_inputs_are_not_modified_and_outputs_are_read_only(rng):
    centres = rng.random((20, 2))
    pts = rng.random((10, 2))
    c0, p0 = centres.copy(), pts.copy()
    space = RBFSpace(centres)
    emb = space.embed(pts)
    emb.deform(np.ones((20, 2)))
    np.testing.assert_array_equal(centres, c0)
    np.testing.assert_array_equal(pts, p0)
    centres[0] = 99.0
    assert space.control_points[0, 0] != 99.0
    for arr in (space.control_points, space.radius, space.H, emb.points, emb.inside):
        with pytest.raises(ValueError):
            arr[0] = 0.0
    assert isinstance(emb, RBFEmbedding)
    assert "RBFSpace(n=20" in repr(space) and "RBFEmbedding(N=10" in repr(emb)


def test_size_is_the_bounding_box_diagonal():
    space = RBFSpace(grid((3, 3), [0.0, 0.0], [3.0, 4.0]))
    assert space.size == pytest.approx(5.0)
    assert (space.n, space.dim) == (9, 2)


def test_blending_of_many_points_raises_a_clear_error(monkeypatch):
    import omffd.rbf.embedding as mod

    space = RBFSpace(grid((4, 4), [0.0, 0.0], [1.0, 1.0]))
    emb = space.embed(np.random.default_rng(0).random((100, 2)))
    monkeypatch.setattr(mod, "_DENSE_LIMIT", 1000)
    with pytest.raises(ValueError, match=r"blending of N = 100 points by n = 16 centres"):
        emb.blending
    with pytest.raises(ValueError, match="blending_gradient of N = 100"):
        emb.blending_gradient()
    assert emb.displacement(np.ones((16, 2))).shape == (100, 2)


@pytest.mark.parametrize(
    "centres, kwargs, match",
    [
        (np.zeros((5, 4)), {}, r"centres must have shape \(n, 2\) or \(n, 3\)"),
        ([[0.0, 0.0], [1.0, 0.0], [0.0, np.nan], [1.0, 1.0]], {}, r"centres must be finite; "
         r"centres \[2\]"),
        ([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 0.0], [2, 2]], {},
         "centres 1 and 3 coincide"),
        ([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], {}, r"at least dim \+ 2 = 4 centres, got 3"),
        ([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]], {}, "centres all lie on a line"),
        (np.eye(3)[:2].T.tolist() + [[1.0, 1.0]], {"radius": 0.0}, "radius must be positive"),
        (np.eye(3)[:2].T.tolist() + [[1.0, 1.0]], {"radius": [1.0, 2.0]},
         r"radius must be a float or have shape \(4,\)"),
        (np.eye(3)[:2].T.tolist() + [[1.0, 1.0]], {"support": "mean"},
         "support must be one of"),
        ([[0.0, 0.0], [1.0, 0.0]], {"polynomial": False}, "support rule needs at least 3"),
    ],
)
def test_invalid_centres_and_options_raise_errors_naming_the_argument(centres, kwargs, match):
    with pytest.raises(ValueError, match=match):
        RBFSpace(centres, **kwargs)


def test_invalid_points_and_displacements_raise_errors_naming_the_argument():
    space = RBFSpace(grid((3, 3), [0.0, 0.0], [1.0, 1.0]))
    with pytest.raises(TypeError, match="polynomial must be a bool"):
        RBFSpace(grid((3, 3), [0.0, 0.0], [1.0, 1.0]), polynomial="yes")
    with pytest.raises(ValueError, match=r"points must have shape \(N, 2\)"):
        space.embed(np.zeros((4, 3)))
    with pytest.raises(ValueError, match=r"points must be finite; points \[1\]"):
        space.embed([[0.0, 0.0], [np.inf, 0.0]])
    with pytest.raises(ValueError, match="outside must be one of"):
        space.locate([[0.0, 0.0]], outside="clip")
    emb = space.embed([[0.5, 0.5]])
    with pytest.raises(ValueError, match=r"dP must have shape \(n, dim\) = \(9, 2\)"):
        emb.displacement(np.zeros((8, 2)))
    with pytest.raises(ValueError, match="dP must be finite"):
        emb.deform(np.full((9, 2), np.nan))
    with pytest.raises(ValueError, match=r"v must have shape \(N, k\) with N = 1"):
        emb.rmatvec(np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r"weights must have shape \(1,\)"):
        list(space.gradient_grams([[0.5, 0.5]], [1.0, 2.0]))


def test_kernel_rows_grow_past_a_short_estimate(monkeypatch, rng):
    import omffd.rbf.evaluation as ev

    space = RBFSpace(rng.random((30, 3)))
    pts = rng.random((300, 3))
    monkeypatch.setattr(ev, "_estimate_nnz", lambda *a: 1)
    monkeypatch.setattr(ev, "_BLOCK", 64)  # many small blocks
    emb = space.embed(pts)
    np.testing.assert_allclose(emb.kernel_matrix.toarray(), dense_kernel(space, pts),
                               atol=1e-14)
    grads = space.kernel(pts, grad=True)
    assert len(grads.gradients) == 3 and grads.gradients[0].nnz == emb.nnz


def test_points_spread_far_beyond_the_supports_are_binned_correctly():
    space = RBFSpace(grid((3, 3), [0.0, 0.0], [1.0, 1.0]), polynomial=False)
    pts = np.array([[0.5, 0.5], [1e22, -1e22], [0.9, 0.1], [-3e21, 5e21]])
    emb = space.embed(pts)
    np.testing.assert_array_equal(emb.inside, [True, False, True, False])
    np.testing.assert_allclose(emb.kernel_matrix.toarray(), dense_kernel(space, pts),
                               atol=1e-14)


@pytest.mark.parametrize("kwargs, exc, match", [
    ({"value": "0.2"}, TypeError, "value must be a real number in"),
    ({"radius": "wide"}, TypeError, "radius must be a float or 9 floats"),
    ({"radius": True}, TypeError, "radius must be a float or 9 floats"),
    ({"support": 3}, ValueError, "support must be one of"),
])
def test_options_of_the_wrong_type_are_rejected_up_front(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        RBFSpace(grid((3, 3), [0.0, 0.0], [1.0, 1.0]), **kwargs)


@pytest.mark.parametrize("rule", [{"value": 0.5}, {"value": 0.2}, {"support": "global"},
                                  {"support": "centre"}])
def test_a_radius_with_a_support_rule_option_is_refused(rule):
    # value (and support) only set the support rule; with radius they were silently ignored
    (name,) = rule
    with pytest.raises(ValueError, match=rf"^radius and {name}: a given radius replaces the "
                                         rf"support rule that {name} sets \(it would be "
                                         r"ignored\): pass one of them$"):
        RBFSpace(grid((3, 3), [0.0, 0.0], [1.0, 1.0]), radius=0.8, **rule)


def test_value_sets_the_kernel_at_the_second_nearest_centre():
    from omffd.rbf.kernel import wendland_c2

    centres = grid((3, 3), [0.0, 0.0], [1.0, 1.0])
    for value in (0.2, 0.5):
        space = RBFSpace(centres, value=value)
        # every centre of this grid (spacing 0.5) has two neighbours at distance 0.5
        np.testing.assert_allclose(wendland_c2(0.5 / space.radius), value, rtol=1e-12)
    assert RBFSpace(centres).radius.tolist() == RBFSpace(centres, value=0.2).radius.tolist()


def test_gradient_grams_take_no_lattice_assembly_method():
    space = RBFSpace(grid((3, 3), [0.0, 0.0], [1.0, 1.0]))
    with pytest.raises(ValueError, match="method must be 'auto' for RBF centres"):
        list(space.gradient_grams([[0.5, 0.5]], [1.0], method="moments"))
