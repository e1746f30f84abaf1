"""MuJoCo joint, dof and actuator addresses are found by name."""

import mujoco
import pytest

from models.bruce_data import JOINT_NAMES
from models.joint_order import mujoco_addresses
from models.loaders import ASSETS, load_mujoco


def test_mujoco_addresses_read_and_command_the_joints_by_name():
    m = load_mujoco(None)
    qadr, vadr, act = mujoco_addresses(m)
    for j, name in enumerate(JOINT_NAMES):
        jid = m.joint(name).id
        assert qadr[j] == m.jnt_qposadr[jid] and vadr[j] == m.jnt_dofadr[jid]
        assert m.actuator_trnid[act[j], 0] == jid
    with pytest.raises(KeyError, match="not in the source order"):
        mujoco_addresses(m, JOINT_NAMES + ("tail",))
    spec = mujoco.MjSpec.from_file(str(ASSETS / "bruce.xml"))
    spec.delete(spec.actuators[0])
    with pytest.raises(KeyError, match="no actuator"):
        mujoco_addresses(spec.compile())
