"""WBCKinematics' per-update read-outs (contact points, frame views) follow every update."""

import numpy as np
import pytest

from wbc.kinematics import WBCKinematics


def test_contact_points_and_frame_views_follow_each_update(robot, make_random_state):
    rng = np.random.default_rng(2)
    kin = WBCKinematics(robot)
    fid = kin.frame_id("sole_l")
    translation, rotation = kin.frame_views(fid)
    for k in range(3):
        kin.update(*make_random_state(rng))
        assert kin.updates == k + 1
        placement = kin.data.oMf[fid]
        np.testing.assert_array_equal(translation, placement.translation)
        np.testing.assert_array_equal(rotation, placement.rotation)
        want = np.array([kin.data.oMf[f].translation for f in kin.contact_frames])
        got = kin.contact_pos
        np.testing.assert_array_equal(got, want)
        got[:] = 0.0  # a copy: the next read is unchanged
        np.testing.assert_array_equal(kin.contact_pos, want)
    with pytest.raises(ValueError):
        translation[0] = 1.0  # the views are read-only


def test_momentum_drift_and_point_drifts_match_the_second_pass(robot, make_random_state):
    """dA_g/dt v from computeAllTerms' dAg equals dh_g/dt of computeCentroidalMomentumTimeVariation at
    vdot = 0, and the contact drifts read the same zero-acceleration kinematics as after that pass
    (the one the update used to run), at random states."""
    import pinocchio as pin

    rng = np.random.default_rng(5)
    kin = WBCKinematics(robot)
    for _ in range(3):
        q, v = make_random_state(rng)
        kin.update(q, v)
        data = kin.model.createData()
        pin.computeAllTerms(kin.model, data, q, v)
        pin.computeCentroidalMomentumTimeVariation(kin.model, data, q, v, np.zeros(kin.nv))
        pin.updateFramePlacements(kin.model, data)
        assert np.abs(data.dhg.vector).max() > 0.1  # a moving state: the term is not trivially zero
        np.testing.assert_allclose(kin.dAg_v, data.dhg.vector, rtol=0, atol=1e-12)
        lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        want = np.concatenate([pin.getFrameClassicalAcceleration(kin.model, data, f, lwa).linear
                               for f in kin.contact_frames])
        np.testing.assert_allclose(kin.contact_drift, want, rtol=0, atol=1e-12)
