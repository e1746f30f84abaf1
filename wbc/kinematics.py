"""One Pinocchio evaluation per tick, shared by every task and constraint of the whole-body QP.

Conventions (Pinocchio free flyer): v = [v_base (body frame), omega_base (body frame), qdot (pin
order)], vdot its time derivative. Point and frame quantities are in the world-aligned frame at the
point (LOCAL_WORLD_ALIGNED) unless said otherwise. "Drift" is Jdot v, the task acceleration at
vdot = 0, i.e. the classical acceleration of a point (or d/dt(A_g v) for the momentum) along the
motion q(t) = q (+) v t with constant v.

The contact points of the QP sit 5 mm (the sphere radius) below the toe/heel sphere centres, along
the foot's own -z axis: a body-fixed point that coincides with the ground contact when the foot is
flat. They are added as frames to a private copy of the model, so the shared model stays untouched.
"""

from __future__ import annotations

import numpy as np

from models import bruce_data as bd

CONTACT_FRAME_SUFFIX = "_contact"
ANKLE_FRAMES = {"l": "ankle_l", "r": "ankle_r"}
SOLE_FRAMES = {"l": "sole_l", "r": "sole_r"}


class WBCKinematics:
    """Pinocchio model copy (with contact frames) and data, updated once per tick by :meth:`update`.

    After an update: M (nv x nv, symmetric), h (bias forces), Ag (centroidal momentum matrix), hg,
    com, vcom, base_rot (world from base) are read-only views of Pinocchio's data, overwritten by
    the next update (copy what must outlive the tick); dAg_v (= dA_g/dt v), Jc (stacked contact
    point Jacobians, world axes) and contact_drift are arrays of this object, also overwritten by
    the next update; contact_pos is computed when read.
    """

    def __init__(self, robot, contact_radius: float = bd.CONTACT_SPHERE_RADIUS):
        pin = robot.pin
        self.pin = pin
        self.robot = robot
        self.model = pin.Model(robot.model)
        self.contact_frames = []
        for name in bd.CONTACT_POINTS:
            if not self.model.existFrame(name):
                raise KeyError(f"the Pinocchio model has no contact frame {name!r}")
            fid = self.model.getFrameId(name)
            parent = self.model.frames[fid]
            below = pin.SE3(np.eye(3), np.array([0.0, 0.0, -contact_radius]))
            frame = pin.Frame(name + CONTACT_FRAME_SUFFIX, parent.parentJoint, fid,
                              parent.placement * below, pin.FrameType.OP_FRAME)
            self.contact_frames.append(self.model.addFrame(frame, False))
        self.data = data = self.model.createData()
        self.nv = self.model.nv
        self.nq = self.model.nq
        self.mass = float(sum(inertia.mass for inertia in self.model.inertias))
        self.v_index = np.asarray(robot.v_index)
        self.q_index = np.asarray(robot.q_index)
        self._frame_ids = {}
        self._lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        self._local = pin.ReferenceFrame.LOCAL
        self.q = pin.neutral(self.model)
        self.v = np.zeros(self.nv)
        # Pinocchio's own arrays, read in place (numpy views of the data's members: valid as long as
        # ``data`` lives, updated by every update()); M as the transpose view of data.M, which is
        # C-contiguous, and symmetric once the triangle Pinocchio leaves empty (if any) is mirrored
        self.M = data.M.T
        self.h = data.nle
        self.Ag = data.Ag
        self.hg = data.hg.vector
        # dA_g/dt v: data.dAg (filled by computeAllTerms) times v, into this array each update
        self.dAg_v = np.zeros(6)
        self._dAg = data.dAg
        self.com = data.com[0]
        self.vcom = data.vcom[0]
        self.base_rot = data.oMi[1].rotation
        n_pts = len(bd.CONTACT_POINTS)
        self.Jc = np.zeros((3 * n_pts, self.nv))
        self.contact_drift = np.zeros(3 * n_pts)
        self._contact_rows = [slice(3 * k, 3 * k + 3) for k in range(len(self.contact_frames))]
        self._contact_slots = tuple(zip(self.contact_frames, self._contact_rows))
        # live views of frame placements (Pinocchio's oMf entries), made once: frame_views()
        self._frame_views = {}
        self._contact_translations = [self.frame_views(fid)[0] for fid in self.contact_frames]
        # flat indices of the strict lower triangle of M and of their mirror entries above the diagonal
        rows, cols = np.tril_indices(self.nv, -1)
        self._lower_flat = rows * self.nv + cols
        self._mirror_flat = cols * self.nv + rows
        # the bytes of the (q, v) of the last update, for is_current()
        self._seen = None
        self._contact_pos = None
        #: number of update() calls so far (a reader of the data can tell which update it sees)
        self.updates = 0
        # does computeAllTerms fill the whole of M (Pinocchio 4) or its upper triangle only?
        probe = pin.randomConfiguration(self.model, -np.ones(self.nq), np.ones(self.nq))
        pin.computeAllTerms(self.model, data, probe, np.zeros(self.nv))
        self._mirror_M = not np.array_equal(data.M, data.M.T)

    def frame_id(self, name: str) -> int:
        fid = self._frame_ids.get(name)
        if fid is None:
            if not self.model.existFrame(name):
                raise KeyError(f"the Pinocchio model has no frame {name!r}")
            fid = self._frame_ids[name] = self.model.getFrameId(name)
        return fid

    def update(self, q: np.ndarray, v: np.ndarray) -> None:
        """Dynamics, centroidal map, Jacobians and zero-acceleration kinematics at (q, v).

        One Pinocchio pass: computeAllTerms gives M, h, the joint Jacobians, c, cdot, A_g, h_g,
        dA_g/dt and, as a by-product of its bias forces, the joint accelerations at vdot = 0 that the
        frame drift terms read. The momentum drift dh_g/dt at vdot = 0 is dA_g/dt v (a 6 x nv
        product; computeCentroidalMomentumTimeVariation would redo the forward pass for it).
        """
        pin, model, data = self.pin, self.model, self.data
        self.q = q
        self.v = v
        self._seen = (q.tobytes(), v.tobytes())
        self._contact_pos = None
        self.updates += 1
        pin.computeAllTerms(model, data, q, v)
        if self._mirror_M:
            # M^T's strict lower triangle (M's upper one) into M^T's upper triangle
            flat = self.M.reshape(-1)
            flat[self._mirror_flat] = flat[self._lower_flat]
        np.matmul(self._dAg, v, out=self.dAg_v)
        pin.updateFramePlacements(model, data)
        lwa = self._lwa
        Jc, drift = self.Jc, self.contact_drift
        jacobian, acceleration = pin.getFrameJacobian, pin.getFrameClassicalAcceleration
        for fid, rows in self._contact_slots:
            Jc[rows] = jacobian(model, data, fid, lwa)[:3]
            drift[rows] = acceleration(model, data, fid, lwa).linear

    @property
    def contact_pos(self) -> np.ndarray:
        """(n_points, 3) world positions of the contact points at the last update (a new array)."""
        if self._contact_pos is None:
            # read from the frames once per update: the estimator and the touchdown test both ask
            self._contact_pos = np.array(self._contact_translations)
        return self._contact_pos.copy()

    def is_current(self, q: np.ndarray, v: np.ndarray) -> bool:
        """True when the last :meth:`update` was at exactly this (q, v), so its terms still hold."""
        return self._seen == (q.tobytes(), v.tobytes())

    def frame_views(self, fid: int) -> tuple[np.ndarray, np.ndarray]:
        """(translation (3,), rotation (3, 3)) of frame ``fid``'s world placement as live read-only
        views of Pinocchio's data, made once: every update() refreshes them in place (copy what must
        outlive the tick). Reading them skips building a placement object per access."""
        views = self._frame_views.get(fid)
        if views is None:
            placement = self.data.oMf[fid]
            views = (placement.translation, placement.rotation)
            for view in views:
                view.flags.writeable = False
            self._frame_views[fid] = views
        return views

    # frame helpers, valid after update()
    def frame_placement(self, name: str):
        return self.data.oMf[self.frame_id(name)]

    def frame_jacobian(self, name: str, local: bool = False) -> np.ndarray:
        """6 x nv frame Jacobian, linear rows first (LOCAL_WORLD_ALIGNED, or LOCAL if asked)."""
        rf = self._local if local else self._lwa
        return self.pin.getFrameJacobian(self.model, self.data, self.frame_id(name), rf)

    def frame_linear_drift(self, name: str) -> np.ndarray:
        """Classical linear acceleration of the frame origin at vdot = 0 (world axes), m/s^2."""
        return self.pin.getFrameClassicalAcceleration(self.model, self.data, self.frame_id(name),
                                                      self._lwa).linear

    def frame_angular_drift(self, name: str, local: bool = False) -> np.ndarray:
        """Angular acceleration of the frame at vdot = 0 (world or frame axes), rad/s^2."""
        rf = self._local if local else self._lwa
        return self.pin.getFrameAcceleration(self.model, self.data, self.frame_id(name), rf).angular

    def base_rotation(self) -> np.ndarray:
        """World-from-base rotation at the last update (a copy; ``base_rot`` is the live view)."""
        return self.base_rot.copy()
