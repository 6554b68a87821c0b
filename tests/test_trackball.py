"""The viewer's orbit-camera math (pure numpy, no window)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from furscene.app.trackball import Trackball, arcball_point, arcball_rotation, orbit, pan, zoom


def _pose(eye, target=(0.0, 0.0, 0.0)):
    from furscene.render.scene import look_at

    return look_at(eye, target)


def _view(pose, p):
    """Camera-space coordinates of world point p."""
    return (np.linalg.inv(pose) @ np.append(p, 1.0))[:3]


@pytest.mark.parametrize("x,y", [(320, 240), (400, 300), (0, 0), (640, 480), (1000, -50)])
def test_arcball_point_is_unit_and_faces_viewer(x, y):
    p = arcball_point(x, y, 640, 480)
    assert np.linalg.norm(p) == pytest.approx(1.0)
    assert p[2] > 0.0
    assert np.sign(p[0]) == np.sign(x - 320) and np.sign(p[1]) == np.sign(y - 240)


def test_arcball_centre_is_straight_at_viewer():
    np.testing.assert_allclose(arcball_point(320, 240, 640, 480), [0, 0, 1])


def test_arcball_point_rejects_empty_window():
    with pytest.raises(ValueError, match="window size must be positive"):
        arcball_point(0, 0, 0, 480)


def test_arcball_continuous_at_rim():
    # the sphere and the hyperbola meet at d^2 = 1/2 (r = 240 px)
    r = 240 * math.sqrt(0.5)
    a = arcball_point(320 + r - 1e-6, 240, 640, 480)
    b = arcball_point(320 + r + 1e-6, 240, 640, 480)
    np.testing.assert_allclose(a, b, atol=1e-6)


def test_arcball_rotation_maps_p0_to_p1_and_is_rotation():
    rng = np.random.default_rng(3)
    for _ in range(20):
        p0, p1 = (v / np.linalg.norm(v) for v in rng.normal(size=(2, 3)))
        R = arcball_rotation(p0, p1)
        np.testing.assert_allclose(R @ p0, p1, atol=1e-12)
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_array_equal(arcball_rotation([0, 0, 1], [0, 0, 1]), np.eye(3))


def test_orbit_keeps_target_and_distance_and_turns_scene_as_asked():
    target = np.array([0.3, -0.2, 0.1])
    pose = _pose([0.3, 0.5, 4.0], target)
    R = arcball_rotation(arcball_point(320, 240, 640, 480), arcball_point(420, 260, 640, 480))
    new = orbit(pose, target, R)
    np.testing.assert_allclose(new[:3, :3] @ new[:3, :3].T, np.eye(3), atol=1e-12)
    assert np.linalg.norm(new[:3, 3] - target) == pytest.approx(np.linalg.norm(pose[:3, 3] - target))
    # the target stays where it was on screen; every other point turns by R about it
    np.testing.assert_allclose(_view(new, target), _view(pose, target), atol=1e-12)
    p = np.array([1.0, 0.4, -0.7])
    vt = _view(pose, target)
    np.testing.assert_allclose(_view(new, p), R @ (_view(pose, p) - vt) + vt, atol=1e-12)


def test_dragging_right_moves_the_near_side_right():
    # grabbing the object: the point facing the camera follows the mouse
    pose = _pose([0.0, 0.0, 5.0])
    tb = Trackball(pose, np.zeros(3), (640, 480), math.radians(40))
    front = np.array([0.0, 0.0, 1.0])
    x0 = _view(tb.pose, front)[0]
    tb.rotate(320, 240, 360, 240)
    assert _view(tb.pose, front)[0] > x0 + 0.1
    tb.rotate(320, 240, 320, 200)  # drag down: the front goes down
    assert _view(tb.pose, front)[1] < -0.05


def test_many_small_drags_stay_orthonormal():
    tb = Trackball(_pose([0.0, 1.0, 3.0]), np.zeros(3), (640, 480), 0.7)
    for k in range(2000):
        tb.rotate(320 + k % 7, 240, 321 + k % 7, 241)
    C = tb.pose[:3, :3]
    np.testing.assert_allclose(C @ C.T, np.eye(3), atol=1e-12)
    assert tb.distance == pytest.approx(math.sqrt(10.0))


def test_pan_moves_target_with_mouse_at_its_depth():
    pose = _pose([0.0, 0.0, 4.0])
    yfov = math.radians(40)
    new, target = pan(pose, np.zeros(3), 48.0, 0.0, 480, yfov)
    # 48 px of 480 at distance 4: the target's image moves right by 0.1 of the view height
    shift = 2 * 4.0 * math.tan(yfov / 2) * 0.1
    np.testing.assert_allclose(target, [-shift, 0, 0], atol=1e-12)
    np.testing.assert_allclose(new[:3, 3], [-shift, 0, 4.0], atol=1e-12)
    np.testing.assert_array_equal(new[:3, :3], pose[:3, :3])
    # the world origin (under the mouse at the start) is now right of centre
    assert _view(new, np.zeros(3))[0] == pytest.approx(shift)


def test_zoom_scales_distance_and_clamps():
    pose = _pose([0.0, 0.0, 4.0])
    np.testing.assert_allclose(zoom(pose, np.zeros(3), 2)[:3, 3], [0, 0, 4.0 * 0.81])
    np.testing.assert_allclose(zoom(pose, np.zeros(3), -1)[:3, 3], [0, 0, 4.0 / 0.9])
    assert zoom(pose, np.zeros(3), 100, min_dist=1.0)[2, 3] == pytest.approx(1.0)
    tb = Trackball(pose, np.zeros(3), (640, 480), 0.7)
    tb.scroll(-1000)
    assert tb.distance == pytest.approx(20 * 4.0)


def test_reset_returns_home_exactly():
    pose = _pose([0.0, 1.0, 3.0])
    tb = Trackball(pose, np.zeros(3), (640, 480), 0.7)
    tb.rotate(100, 100, 200, 300)
    tb.pan(5, 7)
    tb.scroll(3)
    assert not np.array_equal(tb.pose, pose)
    tb.reset()
    np.testing.assert_array_equal(tb.pose, pose)
    np.testing.assert_array_equal(tb.target, np.zeros(3))


def test_bad_pose_is_rejected():
    with pytest.raises(ValueError, match=r"finite \(4, 4\)"):
        orbit(np.eye(3), np.zeros(3), np.eye(3))
    with pytest.raises(ValueError, match=r"finite \(4, 4\)"):
        Trackball(np.full((4, 4), np.nan), np.zeros(3), (640, 480), 0.7)
