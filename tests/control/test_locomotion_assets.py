"""The policy and its interface come from the holosoma-inference wheel; missing files are named."""

import json

import onnxruntime as ort
import pytest

from roboassist_vla.control import PolicyAssetError
from roboassist_vla.control.locomotion_assets import locate_policy
from roboassist_vla.sim.robot import G1_BODY_JOINTS


def test_interface_matches_the_onnx_model(policy_files):
    onnx_path, interface_path = policy_files
    interface = json.loads(interface_path.read_text())
    session = ort.InferenceSession(str(onnx_path), providers=["CPUExecutionProvider"])
    assert (
        sum(interface["obs_dims"][t] for t in interface["obs_terms"])
        == session.get_inputs()[0].shape[-1]
        == 100
    )
    assert interface["obs_terms"] == sorted(interface["obs_terms"])  # the wheel's runner sorts the terms
    assert tuple(interface["dof_names"]) == G1_BODY_JOINTS
    meta = session.get_modelmeta().custom_metadata_map
    assert tuple(json.loads(meta["dof_names"])) == G1_BODY_JOINTS
    assert interface["obs_scales"]["base_ang_vel"] == 0.25 and interface["obs_scales"]["dof_vel"] == 0.05
    assert interface["action_scale"] == 0.25 and interface["rl_rate"] == 50


def test_missing_policy_is_a_one_line_error_naming_the_file(tmp_path, monkeypatch):
    monkeypatch.setenv("ROBOASSIST_HOME", str(tmp_path))
    with pytest.raises(PolicyAssetError) as info:
        locate_policy("fastsac")
    message = str(info.value)
    assert "\n" not in message
    assert str(tmp_path / "assets" / "locomotion" / "fastsac_g1_29dof.onnx") in message
    assert "roboassist assets" in message
