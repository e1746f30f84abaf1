"""Overlay geometry: force arrows, footstep marks, CoM/DCM markers, a text label, the camera rig.

Every animated overlay is a node whose pose is given as (position, quaternion wxyz, scale); an arrow is a
unit-length shape along its local +z, so a force f drawn at point p with ``scale_m_per_n`` is the node at p,
rotated so that +z points along f, scaled by |f| * scale_m_per_n along z.
"""

from __future__ import annotations

import io
from dataclasses import dataclass

import numpy as np

from eco_mpc.viz.scene import _Y_TO_Z, pose_matrix
from models.rotations import quat_wxyz_to_matrix

OVERLAY_PATH = "overlays"
CONTACT_ARROWS = tuple(f"{OVERLAY_PATH}/contact_{name}" for name in ("toe_l", "heel_l", "toe_r", "heel_r"))
PUSH_ARROW = f"{OVERLAY_PATH}/push"
COM_PATH = f"{OVERLAY_PATH}/com"
COM_GROUND_PATH = f"{OVERLAY_PATH}/com_ground"
DCM_PATH = f"{OVERLAY_PATH}/dcm"
DCM_GROUND_PATH = f"{OVERLAY_PATH}/dcm_ground"
FOOTSTEP_PATH = f"{OVERLAY_PATH}/footsteps"
CAMERA_RIG = "/Cameras/default"
LABEL_PATH = "/Cameras/default/label"

CONTACT_COLOUR = 0x20c040
PUSH_COLOUR = 0xff00ff
COM_COLOUR = 0xffd700
DCM_COLOUR = 0x00e5ff
STEP_COLOURS = {"l": 0x2f6fff, "r": 0xff4f4f}
PLANNED_OPACITY = 0.35
FOOT_MARK_SIZE = (0.10, 0.035, 0.003)  # m: toe-to-heel length, width, thickness

# camera: looks at the rig origin (0.25 m above the followed base point) from the front right
CAMERA_TARGET_HEIGHT = 0.25
CAMERA_OFFSET = np.array([0.9, -0.9, 0.25])  # world frame, from the target (m)

_TINY = 1e-6  # scale of a hidden arrow (a zero scale makes a singular matrix)


@dataclass(frozen=True)
class NodePose:
    """A node's pose: position (3,) m, quaternion (w, x, y, z), per-axis scale (3,)."""

    pos: tuple
    quat: tuple = (1.0, 0.0, 0.0, 0.0)
    scale: tuple = (1.0, 1.0, 1.0)

    def matrix(self) -> np.ndarray:
        m = pose_matrix(np.asarray(self.pos, dtype=float), quat_to_matrix(self.quat))
        m[:3, :3] = m[:3, :3] * np.asarray(self.scale, dtype=float)[None, :]
        return m


quat_to_matrix = quat_wxyz_to_matrix


def matrix_to_quat(r: np.ndarray) -> tuple:
    """(w, x, y, z) of a rotation matrix (Shepperd's method, stable for every angle)."""
    tr = np.trace(r)
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = (0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s)
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k])
        v = [0.0, 0.0, 0.0]
        v[i] = 0.25 * s
        v[j] = (r[j, i] + r[i, j]) / s
        v[k] = (r[k, i] + r[i, k]) / s
        q = ((r[k, j] - r[j, k]) / s, *v)
    q = np.asarray(q)
    return tuple(float(c) for c in (q if q[0] >= 0 else -q))


def rotation_z_to(v: np.ndarray) -> np.ndarray:
    """Rotation taking the unit z axis to the direction of v (Rodrigues; identity for |v| = 0)."""
    n = np.linalg.norm(v)
    if n == 0:
        return np.eye(3)
    u = v / n
    c = u[2]
    axis = np.array([-u[1], u[0], 0.0])  # z x u
    s = np.linalg.norm(axis)
    if s < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    k = axis / s
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * kx + (1 - c) * kx @ kx


def arrow_pose(origin, vector, scale_m_per_n: float) -> NodePose:
    """Pose of a unit arrow drawing ``vector`` (N) at ``origin`` (m) with length |vector| * scale."""
    v = np.asarray(vector, dtype=float)
    length = float(np.linalg.norm(v)) * scale_m_per_n
    if not np.all(np.isfinite(origin)) or length < 1e-4:
        return NodePose(tuple(np.nan_to_num(np.asarray(origin, dtype=float))), scale=(_TINY, _TINY, _TINY))
    return NodePose(tuple(float(c) for c in origin), matrix_to_quat(rotation_z_to(v)), (1.0, 1.0, length))


def point_pose(p) -> NodePose:
    return NodePose(tuple(float(c) for c in p))


def hidden_pose() -> NodePose:
    return NodePose((0.0, 0.0, 0.0), scale=(_TINY, _TINY, _TINY))


def footstep_pose(step, z: float = 0.0015) -> NodePose:
    c, s = np.cos(step.yaw / 2), np.sin(step.yaw / 2)
    return NodePose((step.x, step.y, z), (float(c), 0.0, 0.0, float(s)))


def camera_rig_pose(base_xy) -> NodePose:
    return NodePose((float(base_xy[0]), float(base_xy[1]), CAMERA_TARGET_HEIGHT))


def add_arrow(vis, path: str, colour: int, radius: float = 0.004) -> None:
    """A unit arrow along local +z: shaft 0..0.8, head 0.8..1 (cone of 2.5 shaft radii)."""
    import meshcat.geometry as mg

    material = mg.MeshLambertMaterial(color=colour)
    vis[path]["shaft"].set_object(mg.Cylinder(0.8, radius), material)
    vis[path]["shaft"].set_transform(pose_matrix(np.array([0, 0, 0.4]), np.eye(3)) @ _Y_TO_Z)
    vis[path]["head"].set_object(mg.Cylinder(0.2, radiusTop=0.0, radiusBottom=2.5 * radius), material)
    vis[path]["head"].set_transform(pose_matrix(np.array([0, 0, 0.9]), np.eye(3)) @ _Y_TO_Z)


def add_markers(vis) -> None:
    """CoM (gold sphere), DCM (cyan sphere at CoM height) and their ground projections (flat discs)."""
    import meshcat.geometry as mg

    for path, colour in ((COM_PATH, COM_COLOUR), (DCM_PATH, DCM_COLOUR)):
        vis[path].set_object(mg.Sphere(0.012), mg.MeshLambertMaterial(color=colour))
    for path, colour in ((COM_GROUND_PATH, COM_COLOUR), (DCM_GROUND_PATH, DCM_COLOUR)):
        vis[path]["disc"].set_object(mg.Cylinder(0.002, 0.014), mg.MeshLambertMaterial(color=colour))
        vis[path]["disc"].set_transform(_Y_TO_Z)


def add_footsteps(vis, steps, planned: bool) -> list[str]:
    """Flat foot marks; planned ones translucent and slightly larger. Returns the node paths."""
    import meshcat.geometry as mg

    kind = "planned" if planned else "actual"
    grow = 1.15 if planned else 1.0
    size = [FOOT_MARK_SIZE[0] * grow, FOOT_MARK_SIZE[1] * grow, FOOT_MARK_SIZE[2]]
    paths = []
    for i, step in enumerate(steps):
        path = f"{FOOTSTEP_PATH}/{kind}/{i:03d}_{step.side}"
        material = mg.MeshLambertMaterial(color=STEP_COLOURS[step.side],
                                          opacity=PLANNED_OPACITY if planned else 1.0)
        vis[path].set_object(mg.Box(size), material)
        vis[path].set_transform(footstep_pose(step, 0.001 if planned else 0.0015).matrix())
        paths.append(path)
    return paths


def text_png(text: str, height_px: int = 48) -> bytes:
    """The text as a PNG (dark letters on a light panel), for a meshcat texture."""
    from PIL import Image, ImageDraw, ImageFont

    try:
        font = ImageFont.load_default(size=int(height_px * 0.6))
    except TypeError:  # Pillow < 10.1 has one fixed-size default font
        font = ImageFont.load_default()
    probe = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    left, top, right, bottom = probe.textbbox((0, 0), text, font=font)
    w = max(right - left + 24, 32)
    img = Image.new("RGB", (w, height_px), (245, 245, 240))
    ImageDraw.Draw(img).text((12 - left, (height_px - (bottom - top)) // 2 - top), text, fill=(20, 20, 30), font=font)
    buf = io.BytesIO()
    img.save(buf, format="PNG")
    return buf.getvalue()


def set_label(vis, text: str | None, height_m: float = 0.05) -> None:
    """A text panel above the camera target, facing the default camera; None removes it."""
    import meshcat.geometry as mg

    if not text:
        vis[LABEL_PATH].delete()
        return
    png = text_png(text)
    from PIL import Image

    w_px, h_px = Image.open(io.BytesIO(png)).size
    width = height_m * w_px / h_px
    material = mg.MeshBasicMaterial(map=mg.ImageTexture(image=mg.PngImage(png)))
    vis[LABEL_PATH].set_object(mg.Box([width, height_m, 0.001]), material)
    d = np.array([CAMERA_OFFSET[0], CAMERA_OFFSET[1], 0.0])
    d /= np.linalg.norm(d)
    up = np.array([0.0, 0.0, 1.0])
    right = np.cross(up, d)
    vis[LABEL_PATH].set_transform(pose_matrix(np.array([0.0, 0.0, 0.42]), np.column_stack([right, up, d])))


def setup_camera(vis, base_xy=(0.0, 0.0)) -> None:
    """Place the camera rig at the followed point and the camera at CAMERA_OFFSET from it."""
    off = CAMERA_OFFSET
    # the camera node lives in meshcat's y-up 'rotated' frame: world (x, y, z) -> (x, z, -y)
    vis[f"{CAMERA_RIG}/rotated/<object>"].set_property("position", [float(off[0]), float(off[2]), float(-off[1])])
    vis[CAMERA_RIG].set_transform(camera_rig_pose(base_xy).matrix())


FLOOR_PATH = "floor"
FLOOR_SIZE_M = 10.0
FLOOR_TILE_M = 0.25


def checker_png(pixels: int = 64) -> bytes:
    """A 2 x 2 light/dark grey checker PNG (one texture repeat = two floor tiles per side)."""
    from PIL import Image

    half = pixels // 2
    img = Image.new("RGB", (pixels, pixels), (170, 176, 182))
    dark = Image.new("RGB", (half, half), (138, 144, 152))
    img.paste(dark, (0, 0))
    img.paste(dark, (half, half))
    buf = io.BytesIO()
    img.save(buf, format="PNG")
    return buf.getvalue()


def add_floor(vis) -> None:
    """A checkered floor (tiles of FLOOR_TILE_M) with its top face at z = 0, in place of meshcat's grid."""
    import meshcat.geometry as mg

    repeats = FLOOR_SIZE_M / (2 * FLOOR_TILE_M)
    texture = mg.ImageTexture(image=mg.PngImage(checker_png()), wrap=[1000, 1000], repeat=[repeats, repeats])
    vis[FLOOR_PATH].set_object(mg.Box([FLOOR_SIZE_M, FLOOR_SIZE_M, 0.01]),
                               mg.MeshLambertMaterial(color=0xffffff, map=texture))
    vis[FLOOR_PATH].set_transform(pose_matrix(np.array([0.0, 0.0, -0.005]), np.eye(3)))
    vis["/Grid"].set_property("visible", False)


def add_static_scene(vis, scene) -> None:
    """Floor, robot geometry, contact and push arrows and the CoM/DCM markers: what every view draws
    before it poses anything."""
    add_floor(vis)
    scene.add_to(vis)
    for path in CONTACT_ARROWS:
        add_arrow(vis, path, CONTACT_COLOUR)
    add_arrow(vis, PUSH_ARROW, PUSH_COLOUR, radius=0.007)
    add_markers(vis)
