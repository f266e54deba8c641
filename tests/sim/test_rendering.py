"""Offscreen rendering of every camera (real OpenGL through EGL or OSMesa)."""

import os
import subprocess
import sys

import mujoco
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from roboassist_vla.sim import GL_BACKEND
from roboassist_vla.sim.cameras import CameraPlacement
from roboassist_vla.sim.exceptions import ConfigError
from roboassist_vla.sim.gl_backend import backend_works, ensure_gl_backend
from roboassist_vla.sim.poses import ARMS_FORWARD, apply_pose
from roboassist_vla.sim.rendering import CameraRenderer, RenderConfig


def test_a_headless_backend_is_in_force():
    assert GL_BACKEND in ("egl", "osmesa")
    assert os.environ["MUJOCO_GL"] == GL_BACKEND
    assert ensure_gl_backend() == GL_BACKEND  # already chosen: no second probe
    assert backend_works(GL_BACKEND)


def test_every_camera_renders_a_non_constant_image(stage, data):
    model, names = stage
    assert set(names.cameras) == {"global", "head", "left_wrist", "right_wrist"}
    apply_pose(model, data, ARMS_FORWARD)
    with CameraRenderer(model, RenderConfig(width=80, height=60)) as renderer:
        for camera in names.cameras:
            image = renderer.rgb(data, camera)
            assert image.shape == (60, 80, 3) and image.dtype == np.uint8
            assert image.reshape(-1, 3).std(axis=0).max() > 5.0, camera


def _bodies_of(model: mujoco.MjModel, prefix: str) -> set[int]:
    return {i for i in range(model.nbody) if model.body(i).name.startswith(prefix)}


def test_head_camera_sees_both_hands_when_arms_are_raised(stage, data):
    model, _ = stage
    apply_pose(model, data, ARMS_FORWARD)
    with CameraRenderer(model, RenderConfig(width=160, height=120)) as renderer:
        seg = renderer.segmentation(data, "head")
    geom_ids = seg[..., 0][seg[..., 1] == mujoco.mjtObj.mjOBJ_GEOM]
    bodies_seen = set(model.geom_bodyid[np.unique(geom_ids)].tolist())
    for side in ("left", "right"):
        seen = bodies_seen & _bodies_of(model, f"{side}_hand_")
        assert len(seen) >= 3, f"{side} hand parts visible: {seen}"


def test_head_camera_does_not_see_hands_hanging_down(stage):
    """The check above can fail: with the arms down at the sides the hands leave the view."""
    model, _ = stage
    data = mujoco.MjData(model)
    apply_pose(model, data, {"left_elbow_joint": 1.5, "right_elbow_joint": 1.5,
                             "left_shoulder_roll_joint": 0.2, "right_shoulder_roll_joint": -0.2})  # fmt: skip
    with CameraRenderer(model, RenderConfig(width=160, height=120)) as renderer:
        seg = renderer.segmentation(data, "head")
    geom_ids = seg[..., 0][seg[..., 1] == mujoco.mjtObj.mjOBJ_GEOM]
    bodies_seen = set(model.geom_bodyid[np.unique(geom_ids)].tolist())
    assert not bodies_seen & (_bodies_of(model, "left_hand_") | _bodies_of(model, "right_hand_"))


def test_unknown_camera_is_a_one_line_error(stage, data):
    model, _ = stage
    with (
        CameraRenderer(model, RenderConfig(width=32, height=32)) as renderer,
        pytest.raises(ConfigError, match="camera='chest'"),
    ):
        renderer.rgb(data, "chest")


@pytest.mark.parametrize("field,value", [("width", 2), ("height", 100000), ("offsamples", -1)])
def test_render_config_rejects_bad_sizes(field, value):
    with pytest.raises(ConfigError, match=f"render.{field}"):
        RenderConfig(**{field: value})


unit = st.floats(-1.0, 1.0, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(look=st.tuples(unit, unit, unit), up=st.tuples(unit, unit, unit))
def test_camera_axes_are_orthonormal_and_look_where_asked(look, up):
    lv, uv = np.array(look), np.array(up)
    assume(np.linalg.norm(lv) > 1e-3 and np.linalg.norm(np.cross(lv / np.linalg.norm(lv), uv)) > 1e-3)
    axes = np.array(CameraPlacement("world", (0, 0, 0), look, up).xyaxes()).reshape(2, 3)
    right, cam_up = axes
    assert np.allclose([right @ right, cam_up @ cam_up, right @ cam_up], [1, 1, 0], atol=1e-9)
    # MuJoCo cameras look along -z of the camera frame, z = x cross y.
    assert np.allclose(-np.cross(right, cam_up), lv / np.linalg.norm(lv), atol=1e-9)
    assert cam_up @ uv >= -1e-9  # image up leans toward the requested up


@pytest.mark.parametrize(
    "look,up", [((0, 0, 0), (0, 0, 1)), ((0, 0, 2), (0, 0, 1)), ((1e-9, 0, 0), (0, 0, 1))]
)
def test_degenerate_camera_directions_are_rejected(look, up):
    with pytest.raises(ConfigError, match="camera"):
        CameraPlacement("world", (0, 0, 0), look, up).xyaxes()


def _choose_in_fresh_process(preferred: tuple[str, ...]) -> subprocess.CompletedProcess:
    code = (
        "import os\n"
        "from roboassist_vla.sim.gl_backend import ensure_gl_backend\n"
        "os.environ.pop('MUJOCO_GL', None)  # undo the package import's own default choice\n"
        f"print(ensure_gl_backend({preferred!r}))\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)


def test_backend_choice_falls_back_to_the_next_working_one():
    result = _choose_in_fresh_process(("no-such-backend", GL_BACKEND))
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == GL_BACKEND


def test_no_working_backend_is_one_clear_error():
    result = _choose_in_fresh_process(("no-such-backend",))
    assert result.returncode != 0
    assert "RenderBackendError: no offscreen OpenGL backend works (tried no-such-backend)" in result.stderr


def test_rendering_works_when_mujoco_was_imported_first(tmp_path):
    code = (
        "import mujoco\n"
        "import roboassist_vla.sim\n"
        "from roboassist_vla.sim.rendering import CameraRenderer, RenderConfig\n"
        "from roboassist_vla.sim.stage import build_stage\n"
        "model, _ = build_stage()\n"
        "with CameraRenderer(model, RenderConfig(32, 32)) as r:\n"
        "    print(r.rgb(mujoco.MjData(model), 'global').std() > 0, roboassist_vla.sim.GL_BACKEND)\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM", "DISPLAY")}
    result = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["True", GL_BACKEND]
