"""Replay a recorded run in meshcat: one still frame, or a meshcat Animation the browser can scrub.

The animation has one clip per moving node with position, quaternion and scale tracks, one key per display
frame at ``config.fps``; the viewer's "Animations" controls play, pause and scrub it. Actual footsteps
appear at their touchdown time, planned ones are shown for the whole run.
"""

from __future__ import annotations

import numpy as np

from eco_mpc.viz import overlays as ov
from eco_mpc.viz.scene import ROBOT_PATH, RobotScene
from eco_mpc.viz.track import ReplayTrack, ViewConfig


class ReplayPainter:
    """Draws one ReplayTrack into a meshcat visualizer."""

    def __init__(self, vis, scene: RobotScene | None = None, config: ViewConfig = ViewConfig()):
        self.vis = vis
        self.scene = scene or RobotScene()
        self.config = config
        self._actual_paths: list[str] = []

    def draw(self, track: ReplayTrack, label: str | None = None) -> None:
        """(Re)create the robot, the overlays and the label for ``track``; shows its first frame."""
        vis = self.vis
        vis[ROBOT_PATH].delete()
        vis[ov.OVERLAY_PATH].delete()
        ov.add_static_scene(vis, self.scene)
        ov.add_footsteps(vis, track.planned, planned=True)
        self._actual_paths = ov.add_footsteps(vis, track.actual, planned=False)
        ov.setup_camera(vis, track.base_pos[0, :2])
        ov.set_label(vis, label)
        self.show_frame(track, 0)

    def frame_poses(self, track: ReplayTrack, k: int) -> dict[str, ov.NodePose]:
        """Pose of every moving node at display frame k."""
        out = {}
        for path, m in zip(self.scene.paths(), track.geom_poses[k]):
            out[path] = ov.NodePose(tuple(m[:3, 3]), ov.matrix_to_quat(m[:3, :3]))
        cfg = self.config
        for i, path in enumerate(ov.CONTACT_ARROWS):
            f = track.contact_force[k, i] if track.contact[k, i] else np.zeros(3)
            out[path] = ov.arrow_pose(track.contact_points[k, i], f, cfg.force_scale)
        push = track.push_force[k]
        # the arrow ends at the pelvis, pointing along the push
        tip = track.base_pos[k] - push * cfg.push_scale
        out[ov.PUSH_ARROW] = ov.arrow_pose(tip, push, cfg.push_scale)
        com, dcm = track.com[k], track.dcm[k]
        out[ov.COM_PATH] = ov.point_pose(com)
        out[ov.COM_GROUND_PATH] = ov.point_pose((com[0], com[1], 0.001))
        out[ov.DCM_PATH] = ov.point_pose((dcm[0], dcm[1], com[2]))
        out[ov.DCM_GROUND_PATH] = ov.point_pose((dcm[0], dcm[1], 0.0012))
        t = track.times[k]
        for step, path in zip(track.actual, self._actual_paths):
            shown = not np.isfinite(step.t) or step.t <= t + 1e-9
            out[path] = ov.footstep_pose(step) if shown else ov.hidden_pose()
        out[ov.CAMERA_RIG] = ov.camera_rig_pose(track.base_pos[k, :2])
        return out

    def show_frame(self, track: ReplayTrack, k: int) -> None:
        """Set every moving node to frame k with plain transforms (no animation)."""
        for path, pose in self.frame_poses(track, k).items():
            self.vis[path].set_transform(pose.matrix())

    def show_time(self, track: ReplayTrack, t: float) -> int:
        k = track.frame_at(t)
        self.show_frame(track, k)
        return k

    def animation(self, track: ReplayTrack):
        """A meshcat Animation of the whole track (position, quaternion, scale keys per frame)."""
        from meshcat.animation import Animation, AnimationClip, AnimationTrack

        frames = list(range(len(track)))
        series: dict[str, list[ov.NodePose]] = {}
        for k in frames:
            for path, pose in self.frame_poses(track, k).items():
                series.setdefault(path, []).append(pose)
        clips = {}
        for path, poses in series.items():
            # three.js wants quaternions as (x, y, z, w)
            tracks = {
                "position": AnimationTrack("position", "vector3", list(frames),
                                           [[float(c) for c in p.pos] for p in poses]),
                "quaternion": AnimationTrack("quaternion", "quaternion", list(frames),
                                             [[p.quat[1], p.quat[2], p.quat[3], p.quat[0]] for p in poses]),
                "scale": AnimationTrack("scale", "vector3", list(frames),
                                        [[float(c) for c in p.scale] for p in poses]),
            }
            clips[self.vis[path].path] = AnimationClip(tracks=tracks, fps=self.config.fps)
        return Animation(clips=clips, default_framerate=self.config.fps)

    def play(self, track: ReplayTrack, repetitions: int = 1) -> None:
        """Send the animation; the browser plays it ``repetitions`` times and keeps it for scrubbing."""
        self.vis.set_animation(self.animation(track), play=True, repetitions=int(repetitions))
