"""BRUCE as primitive geometry for meshcat, posed by MuJoCo forward kinematics.

Every geom of the MuJoCo model but planes (the floor; meshcat draws its own grid) becomes one meshcat node
``robot/<geom>`` whose transform is the geom's world pose. MuJoCo capsules and cylinders run along their
local z axis and have half-length ``size[1]``; meshcat (three.js) cylinders run along y, so each is drawn
rotated by +90 deg about x inside its node. A capsule is a cylinder with a sphere at each end.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from models import bruce_data as bd

ROBOT_PATH = "robot"

# three.js cylinder axis (y) -> MuJoCo geom axis (z)
_Y_TO_Z = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class GeomSpec:
    """One drawable MuJoCo geom: its index, meshcat node name, MuJoCo type name, size and rgba."""

    index: int
    name: str
    kind: str
    size: tuple[float, float, float]
    rgba: tuple[float, float, float, float]


def rgb_hex(rgba) -> int:
    """0xRRGGBB from an (r, g, b[, a]) in [0, 1]."""
    r, g, b = (int(round(255 * min(max(c, 0.0), 1.0))) for c in rgba[:3])
    return (r << 16) | (g << 8) | b


def pose_matrix(pos: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """4x4 homogeneous transform from a position (3,) and a rotation matrix (3, 3)."""
    out = np.eye(4)
    out[:3, :3] = rot
    out[:3, 3] = pos
    return out


class RobotKinematics:
    """MuJoCo model + data used only for kinematics: qpos from a recorded frame, geom/site poses, CoM.

    ``model`` defaults to models.loaders.load_mujoco(). Joint values are given in the model joint order
    (models.JOINT_NAMES) and written to qpos by name.
    """

    def __init__(self, model=None):
        import mujoco

        from models.loaders import load_mujoco

        self._mj = mujoco
        self.model = load_mujoco() if model is None else model
        self.data = mujoco.MjData(self.model)
        names = {self.model.joint(j).name: j for j in range(self.model.njnt)}
        missing = [n for n in bd.JOINT_NAMES if n not in names]
        if missing:
            raise ValueError(f"the MuJoCo model lacks joints {missing}")
        self.qpos_index = np.array([self.model.jnt_qposadr[names[n]] for n in bd.JOINT_NAMES])
        self.base_body = 1  # the free-floating base is the first body after the world
        self.contact_sites = []
        for name in bd.CONTACT_POINTS:
            sid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, name)
            self.contact_sites.append(int(sid))

    def set_frame(self, base_pos, base_quat_wxyz, q) -> None:
        """Pose the model: base position (m), base quaternion (w, x, y, z), 16 joint angles (rad)."""
        d = self.data
        d.qpos[0:3] = base_pos
        quat = np.asarray(base_quat_wxyz, dtype=float)
        n = np.linalg.norm(quat)
        d.qpos[3:7] = quat / n if n > 0 else (1.0, 0.0, 0.0, 0.0)
        d.qpos[self.qpos_index] = q
        self._mj.mj_kinematics(self.model, d)
        self._mj.mj_comPos(self.model, d)

    def com(self) -> np.ndarray:
        """Whole-robot centre of mass (m, world): subtree CoM of the base body."""
        return self.data.subtree_com[self.base_body].copy()

    def contact_points(self) -> np.ndarray:
        """(4, 3) world positions of the toe/heel sites (models.CONTACT_POINTS order); NaN where absent."""
        out = np.full((4, 3), np.nan)
        for i, sid in enumerate(self.contact_sites):
            if sid >= 0:
                out[i] = self.data.site_xpos[sid]
        return out

    def geom_pose(self, index: int) -> np.ndarray:
        return pose_matrix(self.data.geom_xpos[index], self.data.geom_xmat[index].reshape(3, 3))


def drawable_geoms(model) -> list[GeomSpec]:
    """The geoms to draw: spheres, capsules, ellipsoids, cylinders, boxes (planes, meshes, hfields skipped)."""
    import mujoco

    kinds = {int(mujoco.mjtGeom.mjGEOM_SPHERE): "sphere", int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsule",
             int(mujoco.mjtGeom.mjGEOM_ELLIPSOID): "ellipsoid", int(mujoco.mjtGeom.mjGEOM_CYLINDER): "cylinder",
             int(mujoco.mjtGeom.mjGEOM_BOX): "box"}
    out = []
    for i in range(model.ngeom):
        kind = kinds.get(int(model.geom_type[i]))
        if kind is None or int(model.geom_bodyid[i]) == 0:
            continue
        name = model.geom(i).name or f"geom{i}"
        out.append(GeomSpec(i, f"{i:02d}_{name}", kind, tuple(float(s) for s in model.geom_size[i]),
                            tuple(float(c) for c in model.geom_rgba[i])))
    return out


class RobotScene:
    """Draws the robot's geoms into a meshcat visualizer and poses them from RobotKinematics."""

    def __init__(self, kinematics: RobotKinematics | None = None):
        self.kin = kinematics or RobotKinematics()
        self.geoms = drawable_geoms(self.kin.model)

    def paths(self) -> list[str]:
        return [f"{ROBOT_PATH}/{g.name}" for g in self.geoms]

    def add_to(self, vis) -> None:
        """Create one node per geom (children hold the fixed shape offsets)."""
        import meshcat.geometry as mg

        for g, path in zip(self.geoms, self.paths()):
            material = mg.MeshLambertMaterial(color=rgb_hex(g.rgba), opacity=float(g.rgba[3]))
            node = vis[path]
            if g.kind == "sphere":
                node["shape"].set_object(mg.Sphere(g.size[0]), material)
            elif g.kind == "ellipsoid":
                node["shape"].set_object(mg.Ellipsoid(list(g.size)), material)
            elif g.kind == "box":
                node["shape"].set_object(mg.Box([2 * s for s in g.size]), material)
            else:  # capsule or cylinder: radius size[0], half-length size[1] along local z
                node["shape"].set_object(mg.Cylinder(2 * g.size[1], g.size[0]), material)
                node["shape"].set_transform(_Y_TO_Z)
                if g.kind == "capsule":
                    for end, z in (("cap_a", g.size[1]), ("cap_b", -g.size[1])):
                        node[end].set_object(mg.Sphere(g.size[0]), material)
                        node[end].set_transform(pose_matrix(np.array([0.0, 0.0, z]), np.eye(3)))

    def poses(self) -> list[np.ndarray]:
        """World pose (4x4) of each drawn geom at the current kinematics frame."""
        return [self.kin.geom_pose(g.index) for g in self.geoms]

    def show(self, vis) -> None:
        """Send the current geom poses as plain transforms."""
        for path, pose in zip(self.paths(), self.poses()):
            vis[path].set_transform(pose)
