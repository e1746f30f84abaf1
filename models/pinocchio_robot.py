"""The controllers' rigid-body model: Pinocchio with BRUCE's joint order handled by name.

Pinocchio free-flyer coordinates: q = [p (3), quat (x, y, z, w), joints (pin order)],
v = [v_base in the BODY frame (3), omega in the BODY frame (3), qdot (pin order)].
The bench's state read-out gives the base linear velocity in the WORLD frame and the joints in the
model order; :meth:`PinocchioRobot.configuration` converts.
"""

from __future__ import annotations

import numpy as np

from models.bruce_data import JOINT_NAMES
from models.joint_order import JointOrder, pinocchio_joint_names
from models.loaders import load_pinocchio


class PinocchioRobot:
    """Pinocchio model + data of BRUCE (or a user's URDF) with name-based joint maps."""

    def __init__(self, urdf_path=None, model=None):
        import pinocchio as pin

        self.pin = pin
        self.model = model if model is not None else load_pinocchio(urdf_path)
        self.data = self.model.createData()
        self.order = JointOrder(JOINT_NAMES, pinocchio_joint_names(self.model))
        self.mass = float(sum(inertia.mass for inertia in self.model.inertias))
        self.nq = self.model.nq
        self.nv = self.model.nv
        # index of each model-order joint in the pinocchio velocity vector
        self.v_index = np.array([self.model.joints[self.model.getJointId(n)].idx_v for n in JOINT_NAMES])
        self.q_index = np.array([self.model.joints[self.model.getJointId(n)].idx_q for n in JOINT_NAMES])
        # when the joints fill q[7:] and v[6:] (BRUCE's model), the model-order vectors in those
        # slots' order: configuration_at() then builds q and v with one concatenation each
        full = (np.array_equal(np.sort(self.q_index), np.arange(7, self.nq))
                and np.array_equal(np.sort(self.v_index), np.arange(6, self.nv)))
        self._q_order = np.argsort(self.q_index) if full else None
        self._v_order = np.argsort(self.v_index) if full else None

    def frame_id(self, name: str) -> int:
        if not self.model.existFrame(name):
            raise KeyError(f"the Pinocchio model has no frame {name!r}")
        return self.model.getFrameId(name)

    def configuration(self, base_pos, base_quat_wxyz, q_joints, base_lin_vel_world=None,
                      base_ang_vel_body=None, qdot_joints=None) -> tuple[np.ndarray, np.ndarray]:
        """(q, v) in Pinocchio's conventions from bench-style arrays (joints in model order); the
        quaternion (w, x, y, z) is normalised."""
        return self.configuration_at(self.unit_quaternion(base_quat_wxyz), base_pos, q_joints, base_lin_vel_world,
                                     base_ang_vel_body, qdot_joints)

    def unit_quaternion(self, base_quat_wxyz):
        """The normalised ``pin.Quaternion`` of (w, x, y, z), as :meth:`configuration` takes it."""
        # tolist() gives the same floats as float() of each entry, in one call
        w, x, y, z = (base_quat_wxyz.tolist() if isinstance(base_quat_wxyz, np.ndarray)
                      else (float(c) for c in base_quat_wxyz))
        quat = self.pin.Quaternion(w, x, y, z)
        quat.normalize()
        return quat

    def configuration_at(self, quat, base_pos, q_joints, base_lin_vel_world=None, base_ang_vel_body=None,
                         qdot_joints=None) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`configuration` with the base orientation given as a unit ``pin.Quaternion``
        (:meth:`unit_quaternion`), for a caller that also needs its rotation matrix."""
        n = len(JOINT_NAMES)
        if (self._q_order is not None and base_lin_vel_world is not None and base_ang_vel_body is not None
                and type(q_joints) is np.ndarray and type(qdot_joints) is np.ndarray
                and q_joints.shape == (n,) and qdot_joints.shape == (n,)):
            # the same values as the general form below, in two concatenations
            q = np.concatenate((base_pos, quat.coeffs(), q_joints[self._q_order]), dtype=float)
            v = np.concatenate((quat.conjugate() * np.asarray(base_lin_vel_world, dtype=float), base_ang_vel_body,
                                qdot_joints[self._v_order]), dtype=float)
            return q, v
        q = np.zeros(self.nq)
        q[:3] = base_pos
        q[3:7] = quat.coeffs()
        q[self.q_index] = q_joints
        v = np.zeros(self.nv)
        if base_lin_vel_world is not None:
            v[:3] = quat.conjugate() * np.asarray(base_lin_vel_world, dtype=float)
        if base_ang_vel_body is not None:
            v[3:6] = base_ang_vel_body
        if qdot_joints is not None:
            v[self.v_index] = qdot_joints
        return q, v

    def from_state(self, state) -> tuple[np.ndarray, np.ndarray]:
        """(q, v) from an eco_mpc GroundTruth (bench side: the controllers estimate theirs from the sensors)."""
        return self.configuration(state.base_pos, state.base_quat, state.q, state.base_lin_vel,
                                  state.base_ang_vel, state.qdot)

    def com(self, q: np.ndarray) -> np.ndarray:
        return self.pin.centerOfMass(self.model, self.data, q).copy()

    def frame_position(self, q: np.ndarray, frame: str) -> np.ndarray:
        self.pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self.frame_id(frame)].translation.copy()

    def frame_jacobian(self, q: np.ndarray, frame: str) -> np.ndarray:
        """6 x nv Jacobian of a frame, linear part first, in the world-aligned frame at the frame."""
        pin = self.pin
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        return pin.getFrameJacobian(self.model, self.data, self.frame_id(frame),
                                    pin.ReferenceFrame.LOCAL_WORLD_ALIGNED).copy()

    def integrate(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        return self.pin.integrate(self.model, q, v)
