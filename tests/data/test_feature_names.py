"""Datasets recorded with bare joint names upgrade to LeRobot's motor names in place."""

from __future__ import annotations

import json

import pytest

from roboassist_vla.data.exceptions import DataError
from roboassist_vla.data.feature_names import has_legacy_names, upgrade_feature_names
from roboassist_vla.data.manifest import read_manifest, write_manifest
from roboassist_vla.envs.layout import ActionLayout


@pytest.mark.parametrize("arms,base", [("right", False), ("both", False), ("right", True)])
def test_every_layout_has_the_same_motor_keys_in_state_and_action(arms, base):
    layout = ActionLayout(arms, base=base)
    motors = [n for n in layout.action_features() if n.endswith(".pos")]
    assert [n for n in layout.state_features() if not n.startswith("base_")] == motors
    assert all(n.endswith((".pos", ".vel")) for n in (*layout.state_features(), *layout.action_features()))
    assert len(layout.state_features()) == len(layout.state_names())
    assert len(set(layout.action_features())) == layout.action_dim


def _legacy_info(layout: ActionLayout) -> dict:
    state = {"dtype": "float32", "shape": [layout.state_dim], "names": list(layout.state_names())}
    action = {"dtype": "float32", "shape": [layout.action_dim], "names": list(layout.action_names())}
    wrist = {"dtype": "video", "shape": [32, 32, 3], "names": ["height", "width", "channels"]}
    return {"features": {"observation.state": state, "action": action, "observation.images.wrist": wrist}}


def test_upgrade_renames_names_only_and_refreshes_the_manifest(tmp_path):
    layout = ActionLayout("both")
    (tmp_path / "meta").mkdir()
    info = _legacy_info(layout)
    (tmp_path / "meta" / "info.json").write_text(json.dumps(info))
    write_manifest(tmp_path)
    before = read_manifest(tmp_path)["meta/info.json"]["sha256"]
    assert has_legacy_names(info)
    assert upgrade_feature_names(tmp_path) is True
    upgraded = json.loads((tmp_path / "meta" / "info.json").read_text())
    assert upgraded["features"]["observation.state"]["names"] == list(layout.state_features())
    assert upgraded["features"]["action"]["names"] == list(layout.action_features())
    assert upgraded["features"]["observation.images.wrist"] == info["features"]["observation.images.wrist"]
    assert not has_legacy_names(upgraded)
    assert read_manifest(tmp_path)["meta/info.json"]["sha256"] != before  # verify accepts the new file
    assert upgrade_feature_names(tmp_path) is False  # idempotent


def test_upgrade_refuses_names_of_no_layout(tmp_path):
    (tmp_path / "meta").mkdir()
    info = _legacy_info(ActionLayout("right"))
    info["features"]["action"]["names"][0] = "elbow"
    (tmp_path / "meta" / "info.json").write_text(json.dumps(info))
    with pytest.raises(DataError, match="action names"):
        upgrade_feature_names(tmp_path)
    assert json.loads((tmp_path / "meta" / "info.json").read_text()) == info  # untouched
