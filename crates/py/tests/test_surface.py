"""hfic.Surface and hfic.ContactConstraint: the surfaces' geometry against closed forms, and Φ,
J_Φ, J̇_Φ q̇ (eq. 7, 8, 13) against finite differences and against hfic.Model's Jacobian."""
import numpy as np
import pytest

import hfic
from conftest import LWR, ROOT

Q0 = np.array([0.1, -0.51, 0.1, 1.49, 0.0, -1.14, 0.0])


def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def pose(r, p):
    h = np.eye(4)
    h[:3, :3], h[:3, 3] = r, p
    return h


def test_plane_from_point_normal():
    s = hfic.Surface.plane(point=[0.1, 0.2, 0.3], normal=[0.0, 0.0, 2.0])
    q = s.query([0.5, -0.1, 0.42])
    assert q["phi"] == pytest.approx(0.12, abs=1e-15)
    np.testing.assert_allclose(q["normal"], [0, 0, 1])
    np.testing.assert_allclose(q["closest"], [0.5, -0.1, 0.3], atol=1e-15)
    np.testing.assert_array_equal(q["hessian"], np.zeros((3, 3)))
    assert s.kind == "plane" and s.radius is None


def test_cylinder_and_sphere_closed_forms():
    h = pose(rot_x(0.3), [0.2, -0.1, 0.05])
    cyl = hfic.Surface.cylinder(0.15, half_height=0.4, pose=h)
    assert (cyl.kind, cyl.radius, cyl.half_height) == ("cylinder", 0.15, 0.4)
    np.testing.assert_array_equal(cyl.pose, h)
    # a point 0.05 m outside the lateral surface, 0.1 m along the axis (local +y)
    local = np.array([0.2 * np.cos(0.7), 0.1, -0.2 * np.sin(0.7)])
    p = h[:3, :3] @ local + h[:3, 3]
    q = cyl.query(p)
    assert q["phi"] == pytest.approx(0.05, abs=1e-14)
    radial = h[:3, :3] @ np.array([np.cos(0.7), 0, -np.sin(0.7)])
    np.testing.assert_allclose(q["normal"], radial, atol=1e-14)
    # ∇²φ of a cylinder at distance ρ from its axis: (I − a aᵀ − n nᵀ) / ρ
    a = h[:3, :3] @ np.array([0, 1, 0])
    np.testing.assert_allclose(q["hessian"], (np.eye(3) - np.outer(a, a) - np.outer(radial, radial)) / 0.2,
                               atol=1e-12)
    np.testing.assert_allclose(cyl.point_at(q["uv"]), q["closest"], atol=1e-14)

    sph = hfic.Surface.sphere(0.3, pose=pose(np.eye(3), [1.0, 0.0, 0.0]))
    q = sph.query([1.5, 0.0, 0.0])
    assert q["phi"] == pytest.approx(0.2, abs=1e-15)
    np.testing.assert_allclose(q["normal"], [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(q["hessian"], np.diag([0, 1, 1]) / 0.5, atol=1e-12)
    # its coordinates are singular at the poles: a typed error, not a NaN
    with pytest.raises(hfic.InputError, match="pole"):
        sph.query([1.0, 0.0, 0.5])


def test_meshes():
    # a flat square as a mesh: φ is the height above it, as for the plane
    xs = np.linspace(-0.2, 0.2, 9)
    verts = np.array([[x, y, 0.0] for y in xs for x in xs])
    tris = []
    for i in range(8):
        for j in range(8):
            k = 9 * i + j
            tris += [[k, k + 1, k + 10], [k, k + 10, k + 9]]
    m = hfic.Surface.mesh_from_arrays(verts, tris)
    q = m.query([0.013, -0.021, 0.04])
    assert q["phi"] == pytest.approx(0.04, abs=1e-12)
    np.testing.assert_allclose(q["normal"], [0, 0, 1], atol=1e-12)
    # the shipped freeform part
    panel = hfic.Surface.mesh(ROOT / "models" / "freeform_panel.obj")
    assert panel.kind == "mesh"
    assert np.isfinite(panel.query([0.0, 0.0, 0.1])["phi"])


def test_bad_surfaces_raise_typed_errors():
    with pytest.raises(hfic.InputError, match="radius"):
        hfic.Surface.cylinder(-0.1)
    with pytest.raises(hfic.InputError, match="not a rotation"):
        hfic.Surface.sphere(0.1, pose=pose(2 * np.eye(3), [0, 0, 0]))
    with pytest.raises(hfic.InputError, match="last row"):
        bad = np.eye(4)
        bad[3, 0] = 1.0
        hfic.Surface.plane(pose=bad)
    with pytest.raises(hfic.InputError, match="either pose"):
        hfic.Surface.plane(point=[0, 0, 0])
    with pytest.raises(hfic.InputError, match=r"triangles\[0\]"):
        hfic.Surface.mesh_from_arrays(np.zeros((3, 3)), [[0, 1, 7]])
    with pytest.raises(hfic.ModelFileError):
        hfic.Surface.mesh("/nonexistent/part.obj")
    with pytest.raises(hfic.InputError, match="not finite"):
        hfic.Surface.plane(pose=np.eye(4)).query([0, np.nan, 0])


@pytest.fixture(scope="module", params=["plane", "cylinder", "sphere"])
def contact(request):
    model = hfic.Model.from_urdf(LWR, tool_frame="lwr_tool_tip")
    tip = model.frame_placement(Q0)[:3, 3]
    if request.param == "plane":
        s = hfic.Surface.plane(point=tip, normal=[0.1, -0.2, 1.0])
    elif request.param == "cylinder":
        s = hfic.Surface.cylinder(0.15, pose=pose(rot_x(0.2), tip - [0.0, 0.0, 0.15]))
    else:
        s = hfic.Surface.sphere(0.2, pose=pose(np.eye(3), tip - [0.02, 0.0, 0.2]))
    return model, s, hfic.ContactConstraint(model, s)


def test_constraint_against_finite_differences(contact):
    model, surface, c = contact
    rng = np.random.default_rng(15)
    for _ in range(5):
        q = Q0 + rng.uniform(-0.05, 0.05, 7)
        qd = rng.uniform(-1.0, 1.0, 7)
        e = c.evaluate(q, qd)
        # Φ is the surface's φ at the tool point, J_Φ = nᵀ J_p (eq. 8)
        p = model.frame_placement(q)[:3, 3]
        assert e["phi"] == surface.query(p)["phi"]
        np.testing.assert_allclose(e["j_phi"], e["normal"] @ model.frame_jacobian(q)[:3], atol=1e-14)
        # J_Φ = ∂Φ/∂q, and J̇_Φ q̇ = d/dt (J_Φ(q + t q̇) q̇) at t = 0 (eq. 13), central differences
        h = 1e-6
        fd = np.array([(c.evaluate(q + h * ei, qd)["phi"] - c.evaluate(q - h * ei, qd)["phi"]) / (2 * h)
                       for ei in np.eye(7)])
        np.testing.assert_allclose(e["j_phi"], fd, atol=1e-8)
        jdot = (c.evaluate(q + h * qd, qd)["j_phi"] @ qd - c.evaluate(q - h * qd, qd)["j_phi"] @ qd) / (2 * h)
        assert e["jdot_phi_qd"] == pytest.approx(jdot, abs=1e-7)
        np.testing.assert_allclose(e["j_phi_dot"] @ qd, e["jdot_phi_qd"], atol=1e-12)
        assert e["j_x"].shape == (5, 7)


def test_constraint_input_errors(contact):
    model, surface, c = contact
    with pytest.raises(hfic.InputError, match=r"expected shape \(7,\)"):
        c.evaluate(Q0[:6], np.zeros(7))
    with pytest.raises(hfic.InputError, match="unknown frame"):
        hfic.ContactConstraint(model, surface, tool_frame="no_such_frame")
