"""One configuration path for every command: YAML then --set, `config show`, validation of every
section for every controller type before anything runs, and errors that name the field and range."""

import argparse
import json

import pytest

from eco_mpc.cli import main
from eco_mpc.config import ConfigError, apply_overrides, build, load_sections
from eco_mpc.config_show import field_range, sections, show


def run(argv, capsys):
    rc = main(argv)
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_config_show_lists_every_field_with_default_unit_and_range(capsys):
    rc, out, _ = run(["config", "show", "--json"], capsys)
    assert rc == 0
    rows = json.loads(out)
    fields = {r["field"]: r for r in rows}
    for name in ("sim.sensors.gyro_noise", "actuator.delay_s", "controller.planner.step_time", "controller.wbc.mu",
                 "controller.runtime", "env.randomization.friction", "env.disturbances.force_n",
                 "algorithm.ppo.learning_rate", "runner.actor_hidden", "view.fps"):
        assert name in fields, name
    assert fields["actuator.delay_s"] == {**fields["actuator.delay_s"], "default": "0", "unit": "s",
                                          "range": "[0, 0.1]"}
    assert fields["env.randomization.friction"]["range"] == "[0.01, 5], low <= high"
    assert fields["controller.runtime"]["range"] == "one of auto, torch, onnxruntime"
    for r in rows:  # every numeric field has a unit ('1': dimensionless) and a stated range
        assert r["unit"] != "?", r
        assert r["range"] not in ("", "checked"), r
    # the table is readable text with a header per section
    rc, out, _ = run(["config", "show", "--controller", "stand"], capsys)
    assert rc == 0 and "# controller: read by stand" in out and "controller.kd" in out and "[0, 50]" in out
    assert "env.num_envs" not in out


def test_ranges_are_read_from_the_validators():
    from eco_mpc.simulator import SimConfig

    assert field_range(SimConfig(), "floor_friction") == "[0.01, 5]"
    assert field_range(SimConfig(), "dt") == "fixed at 0.001"
    assert {name for name, _, _ in sections()} == {"sim", "actuator", "controller", "env", "algorithm", "runner",
                                                   "view"}


def test_config_show_validates_a_file_and_overrides(tmp_path, capsys):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("controller:\n  swing:\n    apex_height: 0.02\nenv:\n  randomization:\n    friction: [0.5, 1.5]\n")
    rc, out, _ = run(["config", "show", "--config", str(cfg), "--set", "sim.sensors.gyro_noise=0.01", "--json"], capsys)
    assert rc == 0
    fields = {r["field"]: r for r in json.loads(out)}
    assert fields["controller.swing.apex_height"]["value"] == "0.02"
    assert fields["env.randomization.friction"]["value"] == "[0.5, 1.5]"
    assert fields["sim.sensors.gyro_noise"]["value"] == "0.01"
    rc, _, err = run(["config", "show", "--set", "env.randomization.friction=[0.5,9]"], capsys)
    assert rc == 2 and "env.randomization" in err and "friction" in err and "5.0" in err


@pytest.mark.parametrize("overrides, words", [
    (["controller.foo=1"], ["controller", "unknown field", "foo"]),
    (["actuator=3"], ["actuator", "expected a section"]),
    (["actuator.delay_s=0.5"], ["actuator", "delay_s", "[0.0, 0.1]"]),
    (["sim.sensors.gyro_noise=abc"], ["sim.sensors.gyro_noise", "expected a number", "abc"]),
    (["controller.kp=[1,2]"], ["controller", "kp", "5"]),
    (["nosuch.x=1"], ["unknown config section", "nosuch"]),
])
def test_bad_values_exit_2_naming_the_field_before_any_simulation(overrides, words, tmp_path, capsys):
    # a policy file that does not exist would fail later: the config is refused first
    argv = ["walk", "--controller", "policy", "--policy", str(tmp_path / "none.pt"), "--duration", "0.2"]
    if overrides[0].startswith("controller.kp"):
        argv = ["stand", "--duration", "0.2"]
    for o in overrides:
        argv += ["--set", o]
    rc, out, err = run(argv, capsys)
    assert rc == 2 and "eco-mpc:" not in out, out
    for w in words:
        assert w in err, (w, err)


def test_each_controller_type_validates_its_own_section(capsys):
    for spec, bad in (("mpc", "controller.planner.step_time=5"), ("stand", "controller.pose=crouch"),
                      ("mpc", "controller.swing=3")):
        rc, _, err = run(["walk", "--controller", spec, "--duration", "0.1", "--set", bad], capsys)
        assert rc == 2 and "controller" in err, (spec, err)
    rc, _, err = run(["walk", "--controller", "py:eco_mpc.bench.probes:raising", "--duration", "0.1",
                      "--set", "controller.nope=1"], capsys)
    assert rc == 2 and "raise_at_s" in err


def test_overrides_and_sections():
    values = apply_overrides({"sim": {"gyro_noise": 0.1}}, ["sim.euler_noise=0.2", "controller.swing.apex_height=0.02"])
    assert values == {"sim": {"gyro_noise": 0.1, "euler_noise": 0.2}, "controller": {"swing": {"apex_height": 0.02}}}
    with pytest.raises(ConfigError, match="sim.sensors.gyro_noise is a value, not a section"):
        apply_overrides({}, ["sim.sensors.gyro_noise=1", "sim.sensors.gyro_noise.x=2"])
    with pytest.raises(ConfigError, match="this command knows: view"):
        load_sections(None, ["sim.dt=0.001"], ("view",))
    from eco_mpc.actuator import ActuatorConfig

    with pytest.raises(ConfigError, match=r"actuator: ActuatorConfig.delay_s=0.5 is outside \[0.0, 0.1\]"):
        build(ActuatorConfig, {"delay_s": 0.5}, "actuator")


def _train_args(argv):
    from rl_bridge.train_cli import add_train_commands

    parser = argparse.ArgumentParser()
    add_train_commands(parser.add_subparsers(dest="command"))
    return parser.parse_args(argv)


def test_training_randomization_is_settable_and_flags_do_not_collide(tmp_path):
    from rl_bridge.train_cli import build_env_config, check_training, config_values

    cfg = tmp_path / "train.yaml"
    cfg.write_text("env:\n  randomization:\n    payload_kg: [-0.2, 0.3]\nalgorithm:\n  ppo:\n    entropy_coef: 0.002\n")
    args = _train_args(["train", "--out", str(tmp_path / "r"), "--config", str(cfg),
                        "--set", "env.randomization.friction=0.5,1.5", "--set", "runner.init_std=0.5",
                        "--no-randomize"])
    env_cfg, alg_cfg, runner_cfg, _ = check_training(args)
    assert env_cfg.randomization.friction == (0.5, 1.5) and env_cfg.randomization.payload_kg == (-0.2, 0.3)
    assert env_cfg.randomization.motor_strength == (1.0, 1.0)  # --no-randomize's base, then the overrides
    assert alg_cfg.ppo.entropy_coef == 0.002 and runner_cfg.init_std == 0.5
    assert build_env_config(args, config_values(args)).randomization.friction == (0.5, 1.5)
    clash = _train_args(["train", "--out", "x", "--envs", "8", "--set", "env.num_envs=4"])
    with pytest.raises(ConfigError, match="env.num_envs is given twice"):
        check_training(clash)
    owned = _train_args(["train", "--out", "x", "--set", "runner.out_dir=y"])
    with pytest.raises(ConfigError, match="--out"):
        check_training(owned)


def test_train_and_view_refuse_bad_config_before_running(tmp_path, capsys):
    rc, _, err = run(["train", "--out", str(tmp_path / "r"), "--set", "env.randomization.friction=[0.5,9]"], capsys)
    assert rc == 2 and "env.randomization" in err and "friction" in err
    assert not (tmp_path / "r").exists()
    rc, _, err = run(["train-search", "--out", str(tmp_path / "s"), "--set", "algorithm.ppo.gamma=2"], capsys)
    assert rc == 2 and "gamma" in err and "[0.0, 1.0]" in err
    run_dir = tmp_path / "run"
    assert main(["stand", "--duration", "0.05", "--out", str(run_dir)]) == 0
    rc, _, err = run(["view", str(run_dir), "--set", "view.fps=500", "--screenshot", str(tmp_path / "a.png")], capsys)
    assert rc == 2 and "view" in err and "fps" in err and "120" in err
    rc, _, err = run(["view", str(run_dir), "--fps", "20", "--set", "view.fps=25"], capsys)
    assert rc == 2 and "given twice" in err
    assert show(section="view.fps").count("view.fps") == 1
