"""Plant faults: the bench's changes to the MuJoCo model before a run, from :class:`SimConfig` fields.

- **Payload** (``payload_kg``, ``payload_com``): mass added to the base body, its centre of mass
  ``payload_com`` (m, base frame axes) from the base's own CoM. A positive payload is a point mass
  there (the base inertia grows by the parallel-axis terms); a negative one takes mass off: the base
  keeps its inertia shape scaled by (m0 + payload) / m0 and its CoM moves as if the mass had been
  taken from ``payload_com``.
- **Link mass and CoM errors** (``link_mass_scale``, ``link_mass_error``, ``link_com_error``,
  ``fault_seed``): every body's mass and inertia times ``link_mass_scale`` times a per-body factor
  1 + ``link_mass_error`` N(0, 1) (clipped to [0.5, 1.5]), and its CoM moved by ``link_com_error``
  N(0, 1) per axis (m); the draws come from ``fault_seed``. The controllers' own models keep the
  nominal figures: that is the error.
- **Floor** (:class:`Floor`: ``floor_slope_deg`` about ``floor_slope_axis``, ``floor_step_*``): the
  floor plane through the world origin tilted ('pitch': rising along +x for a positive slope, 'roll':
  rising toward +y, the robot's left at the start), and a box step on it, ``floor_step_height`` high,
  from ``floor_step_x`` to ``floor_step_x + floor_step_length`` along the plane's x axis, 4 m wide.
  The step geom counts as floor for the contact read-out; the fall rule measures the base height
  above the floor under the base (:meth:`Floor.height_above`).
- **Joint friction** (``joint_friction_scale``, ``joint_damping_scale``): the model's dry friction
  (dof_frictionloss) and viscous damping of every joint, scaled.

Without any of these the model is the one :func:`models.loaders.load_mujoco` reads, untouched.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from models import bruce_data as bd

SLOPE_AXES = ("pitch", "roll")
STEP_WIDTH_M = 4.0
STEP_GEOM = "floor_step"
#: the per-body mass factor of a random link-mass error stays in this range
MASS_FACTOR_RANGE = (0.5, 1.5)


@dataclass(frozen=True)
class Floor:
    """The floor's shape: a plane through the world origin, tilted by ``slope_deg`` about ``axis``,
    and an optional box step of ``step_height`` (m) from ``step_x`` to ``step_x + step_length`` along
    the plane's x axis."""

    slope_deg: float = 0.0
    axis: str = "pitch"
    step_height: float = 0.0
    step_x: float = 0.4
    step_length: float = 0.5

    @property
    def flat(self) -> bool:
        return self.slope_deg == 0.0 and self.step_height == 0.0

    @property
    def rotation(self) -> np.ndarray:
        """World from plane frame: the plane's x, y axes in it, its normal as the z column."""
        a = math.radians(self.slope_deg)
        c, s = math.cos(a), math.sin(a)
        if self.axis == "pitch":  # about y by -a: the plane's x axis rises along +x
            return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])
        return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])  # about x by +a: rises toward +y

    @property
    def quat(self) -> np.ndarray:
        """The plane's orientation (w, x, y, z)."""
        h = math.radians(self.slope_deg) / 2.0
        if self.axis == "pitch":
            return np.array([math.cos(h), 0.0, -math.sin(h), 0.0])
        return np.array([math.cos(h), math.sin(h), 0.0, 0.0])

    def _on_step(self, p: np.ndarray, r: np.ndarray) -> bool:
        u, v = float(r[:, 0] @ p), float(r[:, 1] @ p)
        return (self.step_height > 0.0 and self.step_x <= u <= self.step_x + self.step_length
                and abs(v) <= STEP_WIDTH_M / 2)

    def height(self, x: float, y: float) -> float:
        """Height (m) of the floor's top surface at the world point (x, y)."""
        if self.flat:
            return 0.0
        r = self.rotation
        n = r[:, 2]
        z = -(n[0] * x + n[1] * y) / n[2]
        if self._on_step(np.array([x, y, z]), r):
            z += self.step_height / n[2]
        return float(z)

    def height_above(self, pos) -> float:
        """Height (m) of the point ``pos`` above the floor under it (its z on a flat floor)."""
        return float(pos[2]) - self.height(float(pos[0]), float(pos[1]))

    def base_height(self, model, data, point_geoms) -> float:
        """Base z (m) at which the contact spheres ``point_geoms`` rest on the floor, none below it,
        for the joints and base orientation in ``data.qpos`` (sets qpos[2] = 0 and runs the
        kinematics): :func:`models.loaders.ground_base_height` for this floor."""
        data.qpos[2] = 0.0
        mujoco.mj_kinematics(model, data)
        r = self.rotation
        n = r[:, 2]
        lifts = []
        for g in point_geoms:
            c = np.array(data.geom_xpos[g])
            top = self.step_height if self._on_step(c, r) else 0.0
            lifts.append((bd.CONTACT_SPHERE_RADIUS + top - float(n @ c)) / n[2])
        return float(max(lifts))


def floor_of(config) -> Floor:
    """The :class:`Floor` a :class:`eco_mpc.simulator.SimConfig` describes."""
    return Floor(config.floor_slope_deg, config.floor_slope_axis, config.floor_step_height, config.floor_step_x,
                 config.floor_step_length)


def _needs_spec(config) -> bool:
    return (config.payload_kg != 0.0 or config.link_mass_scale != 1.0 or config.link_mass_error > 0.0
            or config.link_com_error > 0.0 or not floor_of(config).flat)


def build_plant(config):
    """(MjModel, floor geom ids) of a :class:`eco_mpc.simulator.SimConfig`: the MJCF of
    ``config.model_path`` (BRUCE by default) with the config's faults applied."""
    from models.loaders import MJCF_PATH, ModelLoadError, load_mujoco

    model = load_mujoco(config.model_path)  # the checks and errors of a plain load
    if _needs_spec(config):
        spec = mujoco.MjSpec.from_file(str(MJCF_PATH if config.model_path is None else Path(config.model_path)))
        _mass_faults(spec, config)
        _floor_geoms(spec, floor_of(config))
        try:
            model = spec.compile()
        except ValueError as exc:
            raise ModelLoadError(f"the plant faults give an invalid model: {exc}") from exc
    joints = slice(6, None)  # past the free joint
    if config.joint_friction_scale != 1.0:
        model.dof_frictionloss[joints] *= config.joint_friction_scale
    if config.joint_damping_scale != 1.0:
        model.dof_damping[joints] *= config.joint_damping_scale
    floors = [model.geom("floor").id]
    if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, STEP_GEOM) >= 0:
        floors.append(model.geom(STEP_GEOM).id)
    return model, tuple(floors)


def _full_inertia(body) -> np.ndarray:
    ixx, iyy, izz, ixy, ixz, iyz = (float(v) for v in body.fullinertia)
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def _set_full_inertia(body, inertia: np.ndarray) -> None:
    body.fullinertia = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]


def _parallel_axis(mass: float, d: np.ndarray) -> np.ndarray:
    return mass * (float(d @ d) * np.eye(3) - np.outer(d, d))


def _mass_faults(spec, config) -> None:
    bodies = [b for b in spec.bodies if b.name != "world" and b.mass > 0.0]
    for b in bodies:
        if np.isnan(b.fullinertia[0]):  # diagonal inertia given: keep it as a full matrix from here on
            rot = np.empty(9)
            mujoco.mju_quat2Mat(rot, np.asarray(b.iquat, dtype=float))
            rot = rot.reshape(3, 3)
            _set_full_inertia(b, rot @ np.diag(np.asarray(b.inertia, dtype=float)) @ rot.T)
    rng = np.random.default_rng(config.fault_seed)
    z_mass = rng.standard_normal(len(bodies))
    z_com = rng.standard_normal((len(bodies), 3))
    for b, zm, zc in zip(bodies, z_mass, z_com):
        factor = config.link_mass_scale * float(np.clip(1.0 + config.link_mass_error * zm, *MASS_FACTOR_RANGE))
        if factor != 1.0:
            b.mass = b.mass * factor
            _set_full_inertia(b, factor * _full_inertia(b))
        if config.link_com_error > 0.0:
            b.ipos = np.asarray(b.ipos, dtype=float) + config.link_com_error * zc
    if config.payload_kg != 0.0:
        _add_payload(spec.body("base_link"), config.payload_kg, np.asarray(config.payload_com, dtype=float))


def _add_payload(base, payload_kg: float, offset: np.ndarray) -> None:
    m0, c0, i0 = float(base.mass), np.asarray(base.ipos, dtype=float), _full_inertia(base)
    m = m0 + payload_kg
    if m <= 0.0:
        raise ValueError(f"SimConfig.payload_kg={payload_kg} leaves the base body no mass ({m0:.3f} kg)")
    c = c0 + (payload_kg / m) * offset
    if payload_kg > 0.0:
        inertia = i0 + _parallel_axis(m0, c0 - c) + _parallel_axis(payload_kg, c0 + offset - c)
    else:
        inertia = (m / m0) * i0
    base.mass, base.ipos = m, c
    _set_full_inertia(base, inertia)


def _floor_geoms(spec, floor: Floor) -> None:
    if floor.flat:
        return
    plane = spec.geom("floor")
    plane.quat = floor.quat
    if floor.step_height > 0.0:
        r = floor.rotation
        centre = r @ np.array([floor.step_x + floor.step_length / 2, 0.0, floor.step_height / 2])
        spec.worldbody.add_geom(
            name=STEP_GEOM, type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[floor.step_length / 2, STEP_WIDTH_M / 2, floor.step_height / 2],
            pos=centre, quat=floor.quat, friction=plane.friction, condim=plane.condim, contype=plane.contype,
            conaffinity=plane.conaffinity, solref=plane.solref, solimp=plane.solimp, rgba=[0.55, 0.5, 0.4, 1.0])

