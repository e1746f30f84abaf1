"""Generated model files stay in step with the figures, and bad files give clear errors."""

import numpy as np
import pytest

import models
from models import bruce_data as bd
from models.loaders import MJCF_PATH, URDF_PATH, ModelLoadError
from models.mjcf import build_mjcf, standing_qpos
from models.urdf import build_urdf


def test_committed_assets_equal_the_generated_files():
    assert MJCF_PATH.read_text() == build_mjcf(standing_qpos()), "run `python -m models` to regenerate"
    assert URDF_PATH.read_text() == build_urdf(), "run `python -m models` to regenerate"


def test_mjcf_has_what_the_bench_needs():
    m = models.load_mujoco()
    assert m.nu == 16 and m.nq == 23 and m.nv == 22
    assert abs(m.opt.timestep - 0.001) < 1e-12
    for name in ("imu_gyro", "imu_acc", "imu_quat"):
        m.sensor(name)
    for name in bd.CONTACT_POINTS:
        assert m.geom(name).size[0] == bd.CONTACT_SPHERE_RADIUS
    arm = {j.name: j.armature for j in bd.JOINTS}
    for name in bd.LEG_JOINT_NAMES:
        assert m.joint(name).armature[0] == pytest.approx(arm[name])
    assert m.key("stand") is not None


@pytest.mark.parametrize("loader,suffix", [(models.load_mujoco, ".xml"), (models.load_pinocchio, ".urdf")])
def test_missing_file_names_the_path(tmp_path, loader, suffix):
    path = tmp_path / f"nope{suffix}"
    with pytest.raises(FileNotFoundError, match="nope"):
        loader(path)


@pytest.mark.parametrize("loader,suffix", [(models.load_mujoco, ".xml"), (models.load_pinocchio, ".urdf")])
def test_malformed_file_names_the_path_and_problem(tmp_path, loader, suffix):
    path = tmp_path / f"broken{suffix}"
    path.write_text("<robot name='x'><link name='a'>")  # truncated XML
    with pytest.raises(ModelLoadError, match="broken") as info:
        loader(path)
    assert "malformed" in str(info.value)


@pytest.mark.parametrize("loader,suffix", [(models.load_mujoco, ".xml"), (models.load_pinocchio, ".urdf")])
def test_empty_file(tmp_path, loader, suffix):
    path = tmp_path / f"empty{suffix}"
    path.write_text("")
    with pytest.raises(ModelLoadError, match="empty"):
        loader(path)


def test_a_valid_model_that_is_not_bruce_is_refused_with_the_missing_joints(tmp_path):
    path = tmp_path / "box.xml"
    path.write_text("<mujoco><worldbody><body><freejoint/><geom size='0.1'/></body></worldbody></mujoco>")
    with pytest.raises(ModelLoadError, match="hip_yaw_l"):
        models.load_mujoco(path)
    assert models.load_mujoco(path, require_bruce_joints=False).nq == 7


def test_user_copy_of_the_model_loads(tmp_path):
    path = tmp_path / "mine.xml"
    path.write_text(MJCF_PATH.read_text())
    assert models.load_mujoco(path).nu == 16
    upath = tmp_path / "mine.urdf"
    upath.write_text(URDF_PATH.read_text())
    assert models.load_pinocchio(upath).nv == 22


def test_poses_have_sixteen_joints_inside_limits():
    lo = np.array([j.lower for j in bd.JOINTS])
    hi = np.array([j.upper for j in bd.JOINTS])
    for name, pose in bd.POSES.items():
        assert pose.shape == (16,)
        assert np.all(pose >= lo) and np.all(pose <= hi), name
