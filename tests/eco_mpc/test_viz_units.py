"""Replay maths and file handling of eco_mpc.viz, checked against hand-computed cases and MuJoCo."""

import json

import mujoco
import numpy as np
import pytest

from eco_mpc.viz import overlays as ov
from eco_mpc.viz.footsteps import Footstep, actual_footsteps, load_footstep_files
from eco_mpc.viz.runs import RunDirError, case_label, load_run, run_dirs
from eco_mpc.viz.scene import RobotKinematics, RobotScene
from eco_mpc.viz.track import ViewConfig, dcm_from_com, window
from models import bruce_data as bd


def _quat(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    return np.r_[np.cos(angle / 2), np.sin(angle / 2) * axis]


def test_dcm_of_a_constant_velocity_com_is_com_plus_v_over_omega():
    t = np.linspace(0.0, 1.0, 101)
    v = np.array([0.3, -0.1])
    com = np.column_stack([0.1 + v[0] * t, 0.2 + v[1] * t, np.full_like(t, 0.36)])
    omega = np.sqrt(9.81 / 0.365)
    dcm = dcm_from_com(t, com, omega)
    np.testing.assert_allclose(dcm, com[:, :2] + v / omega, atol=1e-12)
    assert abs(ViewConfig().omega - omega) < 1e-12


def test_view_config_ranges_are_named():
    with pytest.raises(ValueError, match="speed"):
        ViewConfig(speed=0.0)
    with pytest.raises(ValueError, match="force_scale"):
        ViewConfig(force_scale=0.0)
    with pytest.raises(ValueError, match="fps"):
        ViewConfig(fps=500)


def test_window_clips_and_rejects():
    t = np.linspace(0.001, 1.0, 1000)
    assert window(t, None, None) == (0.001, 1.0)
    assert window(t, 0.2, 5.0) == (0.2, 1.0)
    with pytest.raises(ValueError, match="after the end"):
        window(t, 2.0, None)
    with pytest.raises(ValueError, match="before --start"):
        window(t, 0.5, 0.4)


@pytest.mark.parametrize("v", [(1, 0, 0), (0, 0, 1), (0, 0, -2), (0.3, -0.4, 0.5), (-1, 1e-9, 0)])
def test_arrow_pose_points_along_the_force_with_scaled_length(v):
    v = np.array(v, float)
    pose = ov.arrow_pose((0.1, 0.2, 0.3), v, 0.005)
    m = pose.matrix()
    # the tip of the unit arrow (0, 0, 1) lands at origin + v * scale
    tip = m @ np.array([0, 0, 1.0, 1.0])
    np.testing.assert_allclose(tip[:3], np.array([0.1, 0.2, 0.3]) + 0.005 * v, atol=1e-9)
    r = ov.quat_to_matrix(pose.quat)
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-9)


def test_zero_force_arrow_is_hidden():
    pose = ov.arrow_pose((0, 0, 0), np.zeros(3), 0.005)
    assert max(pose.scale) < 1e-5


def test_quaternion_round_trip_over_many_rotations():
    rng = np.random.default_rng(1)
    for _ in range(200):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        back = np.array(ov.matrix_to_quat(ov.quat_to_matrix(q)))
        assert min(np.linalg.norm(back - q), np.linalg.norm(back + q)) < 1e-9


def test_geom_poses_match_mujoco_forward_and_capsule_shapes_follow_the_geom_axis():
    kin = RobotKinematics()
    scene = RobotScene(kin)
    rng = np.random.default_rng(0)
    base_pos = np.array([0.3, -0.2, 0.41])
    quat = _quat((0.2, 1.0, 0.3), 0.4)
    q = bd.POSES["vendor_stance"] + rng.normal(0, 0.1, 16)
    kin.set_frame(base_pos, quat, q)
    # an independent posing through qpos by joint name and mj_forward
    m = kin.model
    d = mujoco.MjData(m)
    d.qpos[:3], d.qpos[3:7] = base_pos, quat
    for name, value in zip(bd.JOINT_NAMES, q):
        d.qpos[m.joint(name).qposadr[0]] = value
    mujoco.mj_forward(m, d)
    kinds = {g.kind for g in scene.geoms}
    assert {"box", "capsule", "sphere", "cylinder"} <= kinds
    assert all(int(m.geom_type[g.index]) != int(mujoco.mjtGeom.mjGEOM_PLANE) for g in scene.geoms)
    for g, pose in zip(scene.geoms, scene.poses()):
        np.testing.assert_allclose(pose[:3, 3], d.geom_xpos[g.index], atol=1e-12)
        np.testing.assert_allclose(pose[:3, :3], d.geom_xmat[g.index].reshape(3, 3), atol=1e-12)
    # CoM: mass-weighted mean of the body CoMs
    com = (m.body_mass[1:, None] * d.xipos[1:]).sum(0) / m.body_mass[1:].sum()
    np.testing.assert_allclose(kin.com(), com, atol=1e-12)
    # toe/heel sites are the contact-sphere centres
    for i, name in enumerate(bd.CONTACT_POINTS):
        np.testing.assert_allclose(kin.contact_points()[i], d.geom_xpos[m.geom(name).id], atol=1e-12)


def test_actual_footsteps_from_contacts_ignore_chatter():
    n = 400
    t = 0.001 * np.arange(1, n + 1)
    contact = np.zeros((n, 4), bool)
    contact[:, 0:2] = True                   # left foot down throughout
    contact[:100, 2:4] = True                # right down, lifts at k = 100
    contact[150, 2] = True                   # 1 ms toe scuff in swing: not a step
    contact[250:, 3] = True                  # heel strike at k = 250, toe at 260
    contact[260:, 2] = True
    points = np.zeros((n, 4, 3))
    points[:, 0] = (0.05, 0.07, 0.005)
    points[:, 1] = (-0.035, 0.07, 0.005)
    points[:, 2] = (0.05, -0.07, 0.005)
    points[:, 3] = (-0.035, -0.07, 0.005)
    # after the step the right foot sits 0.1 m ahead, turned by 90 deg
    points[200:, 2] = (0.15, -0.07 + 0.0425, 0.005)
    points[200:, 3] = (0.15, -0.07 - 0.0425, 0.005)
    steps = actual_footsteps(t, contact, points, min_stance_s=0.05)
    assert [s.side for s in steps] == ["l", "r", "r"]
    assert steps[2].t == pytest.approx(t[250])
    assert (steps[2].x, steps[2].y) == pytest.approx((0.15, -0.07))
    assert steps[2].yaw == pytest.approx(np.pi / 2)
    assert steps[0].x == pytest.approx(0.0075) and steps[0].yaw == pytest.approx(0.0)


def test_footsteps_json_and_plan_npz(tmp_path):
    assert load_footstep_files(tmp_path) == ([], None)
    np.savez(tmp_path / "plan.npz", planned=np.array([[0.1, 0.07, 0.0], [0.2, -0.07, 0.1]]),
             planned_side=np.array([0, 1]), planned_t=np.array([0.4, 0.8]))
    planned, actual = load_footstep_files(tmp_path)
    assert actual is None
    assert planned == [Footstep("l", 0.1, 0.07, 0.0, 0.4), Footstep("r", 0.2, -0.07, 0.1, 0.8)]
    (tmp_path / "footsteps.json").write_text(json.dumps(
        {"planned": [{"side": "r", "x": 0.3, "y": -0.07}],
         "actual": [{"side": "left", "x": 0, "y": 0.07, "t": 0.1, "forced": False}]}))
    planned, actual = load_footstep_files(tmp_path)
    assert planned[0].side == "r" and planned[0].yaw == 0.0
    assert actual == [Footstep("l", 0.0, 0.07, 0.0, 0.1)]
    (tmp_path / "footsteps.json").write_text(json.dumps({"planned": [{"side": "x", "x": 0, "y": 0}]}))
    with pytest.raises(ValueError, match="side"):
        load_footstep_files(tmp_path)
    (tmp_path / "footsteps.json").write_text(json.dumps({"planned": [{"x": 0}]}))
    with pytest.raises(ValueError, match="needs 'side'"):
        load_footstep_files(tmp_path)


def _fake_run(path, n=10, **summary):
    path.mkdir(parents=True)
    np.savez(path / "trajectory.npz", t=0.001 * np.arange(1, n + 1), base_pos=np.zeros((n, 3)),
             base_quat=np.tile([1.0, 0, 0, 0], (n, 1)), q=np.zeros((n, 16)))
    (path / "summary.json").write_text(json.dumps(summary))


def test_run_and_sweep_directories(tmp_path):
    with pytest.raises(RunDirError, match="not found"):
        run_dirs(tmp_path / "missing")
    with pytest.raises(RunDirError, match="neither trajectory.npz"):
        run_dirs(tmp_path)
    _fake_run(tmp_path / "sweep" / "b_case", fell=True, fall_reason="tilt", force=30, direction=90)
    _fake_run(tmp_path / "sweep" / "a_case", fell=False,
              pushes=[{"start_s": 0.5, "duration_s": 0.1, "force": [0.0, 20.0, 0.0]}])
    (tmp_path / "sweep" / "notes").mkdir()
    cases = run_dirs(tmp_path / "sweep")
    assert [c.name for c in cases] == ["a_case", "b_case"]
    assert run_dirs(cases[0]) == [cases[0]]
    assert load_run(cases[0]).label == "a_case | push 20 N at 90 deg, 100 ms from 0.50 s | stood"
    assert load_run(cases[1]).label == "b_case | force 30 | direction 90 | FELL (tilt)"
    assert case_label({}) == ""
    # a push sweep keeps its replays one level down, each named by a replay.json
    _fake_run(tmp_path / "push" / "replays" / "dir_090", fell=True, duration_s=3.0)
    (tmp_path / "push" / "replays" / "dir_090" / "replay.json").write_text(json.dumps(
        {"force_n": 23.5, "direction_deg": 90.0, "duration_s": 0.1, "timing": "left"}))
    (tmp_path / "push" / "replays" / "dir_180.tmp").mkdir()
    cases = run_dirs(tmp_path / "push")
    assert [c.name for c in cases] == ["dir_090"]
    assert load_run(cases[0]).label == "dir_090 | force 23.5 N | direction 90 deg | pulse 100 ms | timing left | FELL"
    bad = tmp_path / "bad"
    bad.mkdir()
    np.savez(bad / "trajectory.npz", t=np.zeros(3), base_pos=np.zeros((3, 3)))
    with pytest.raises(RunDirError, match="lacks the arrays"):
        load_run(bad)


def test_label_png_is_an_image_wider_for_longer_text():
    from PIL import Image
    import io

    short = Image.open(io.BytesIO(ov.text_png("ab")))
    long = Image.open(io.BytesIO(ov.text_png("a much longer label | FELL")))
    assert short.size[1] == long.size[1] == 48
    assert long.size[0] > short.size[0]


def test_track_of_a_minimal_run_samples_speed_over_fps(tmp_path):
    from eco_mpc.viz.track import build_track

    _fake_run(tmp_path / "run", n=1000)
    run = load_run(tmp_path / "run")
    scene = RobotScene()
    track = build_track(run, scene, ViewConfig(fps=30, speed=2.0))
    assert len(track) == int(np.floor(0.999 * 15)) + 1
    np.testing.assert_allclose(np.diff(track.times), 2.0 / 30)
    assert not track.contact.any() and not track.actual
    part = build_track(run, scene, ViewConfig(fps=30, speed=1.0), start_s=0.5, end_s=0.6)
    assert part.times[0] == pytest.approx(0.5) and part.times[-1] <= 0.6 + 1e-9 and len(part) == 4
    # a robot at rest: the DCM sits on the CoM
    np.testing.assert_allclose(part.dcm, part.com[:, :2], atol=1e-12)


def test_the_dcm_overlay_uses_the_runs_own_com_height():
    from eco_mpc.viz.track import LIP_HEIGHT_M, lip_height_of

    assert lip_height_of({"controller_config": {"type": "mpc_walker", "com_height": 0.34}}) == 0.34
    assert lip_height_of({"controller_config": {"planner": {"z_com": 0.38}}}) == 0.38
    assert lip_height_of({"controller_config": {"type": "policy"}}) == LIP_HEIGHT_M
    assert lip_height_of({}) == LIP_HEIGHT_M
    # the height the planner ran with wins over the configured one (the library gait sets its own)
    assert lip_height_of({"controller_config": {"com_height": 0.365},
                          "controller_stats": {"lip_height_m": 0.41}}) == 0.41
