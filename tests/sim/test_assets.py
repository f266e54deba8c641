"""Missing or corrupt robot assets fail with one line that names the file."""

import shutil
from pathlib import Path

import pytest

from roboassist_vla.paths import assets_root
from roboassist_vla.sim.assets import G1_XML_NAME, g1_dir, locate_g1_assets, referenced_meshes
from roboassist_vla.sim.exceptions import AssetError
from roboassist_vla.sim.robot import G1Config
from roboassist_vla.sim.stage import StageConfig, build_stage


@pytest.fixture
def asset_copy(tmp_path, monkeypatch) -> Path:
    """A private copy of the decimated G1 assets under a temporary ROBOASSIST_HOME."""
    source = g1_dir()
    monkeypatch.setenv("ROBOASSIST_HOME", str(tmp_path))
    target = assets_root() / "g1"
    target.mkdir(parents=True)
    shutil.copy(source / G1_XML_NAME, target / G1_XML_NAME)
    shutil.copytree(source / "meshes_decimated", target / "meshes_decimated")
    return target


def _one_line(err: pytest.ExceptionInfo) -> str:
    message = str(err.value)
    assert "\n" not in message
    return message


def test_a_copy_of_the_assets_builds(asset_copy):
    model, _ = build_stage(StageConfig(robot=G1Config()))
    assert model.nu == 41


def test_missing_model_file_names_it(asset_copy):
    (asset_copy / G1_XML_NAME).unlink()
    with pytest.raises(AssetError) as err:
        build_stage(StageConfig())
    assert str(asset_copy / G1_XML_NAME) in _one_line(err)
    assert "roboassist assets" in str(err.value)


def test_missing_mesh_names_it(asset_copy):
    victim = referenced_meshes(asset_copy / G1_XML_NAME)[3]
    (asset_copy / "meshes_decimated" / victim).unlink()
    with pytest.raises(AssetError) as err:
        locate_g1_assets("decimated")
    assert victim in _one_line(err) and "missing" in str(err.value)


def test_corrupt_mesh_names_it(asset_copy):
    victim = asset_copy / "meshes_decimated" / "pelvis.STL"
    victim.write_bytes(victim.read_bytes()[:500])  # truncated binary STL
    with pytest.raises(AssetError) as err:
        build_stage(StageConfig())
    line = _one_line(err)
    assert "pelvis.STL" in line and "unreadable" in line


def test_corrupt_model_file_names_it(asset_copy):
    (asset_copy / G1_XML_NAME).write_text("<mujoco><worldbody><body name='pelvis'>")
    with pytest.raises(AssetError) as err:
        build_stage(StageConfig())
    assert G1_XML_NAME in _one_line(err)


def test_original_meshes_missing_is_reported(asset_copy):
    with pytest.raises(AssetError, match="meshes"):
        locate_g1_assets("original")
