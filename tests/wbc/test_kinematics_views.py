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
