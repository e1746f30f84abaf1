"""``eco-mpc config show``: every config field of every section with its default, unit and range.

Ranges are not written down a second time: each is read from the dataclass's own validation, by
building the section with a value far above and far below the default and reading the interval the
refusal names (so the table cannot drift from the checks). Units come from the field name's suffix
(``_s``, ``_m``, ``_n``, ``_nm``, ...) or from :data:`UNITS`; '1' marks a dimensionless number.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re

FAR = 1e9  # the probe value; never a real bound

SUFFIX_UNITS = (("_mps", "m/s"), ("_radps", "rad/s"), ("_rad", "rad"), ("_deg", "deg"), ("_nm", "N m"),
                ("_kg", "kg"), ("_ohm", "ohm"), ("_s", "s"), ("_m", "m"), ("_n", "N"), ("_w", "W"), ("_j", "J"))

_GAIN_KP, _GAIN_KD = "N m/rad", "N m s/rad"
_TASK_KP, _TASK_KD = "1/s^2", "1/s"

#: unit of every field the suffix rule does not cover, per class ('*': the class's default)
UNITS: dict[str, dict[str, str]] = {
    "SimConfig": {"model_path": "", "dt": "s", "init_joint_noise": "rad", "floor_friction": "1", "payload_com": "m",
                  "link_mass_scale": "1", "link_mass_error": "1", "link_com_error": "m", "fault_seed": "1",
                  "floor_step_height": "m", "floor_step_x": "m", "floor_step_length": "m",
                  "joint_friction_scale": "1", "joint_damping_scale": "1", "randomization": "",
                  "randomization_scale": "1"},
    "SensorConfig": {"model": "", "gyro_bias_std": "rad/s", "acc_bias_std": "m/s^2", "tilt_bias_std": "rad",
                     "yaw_bias_std": "rad", "orientation_noise": "rad", "encoder_filter": "1", "gyro_noise": "rad/s",
                     "joint_pos_noise": "rad", "joint_vel_noise": "rad/s", "euler_noise": "rad"},
    "EstimatorConfig": {"kind": "", "accel_noise": "m/s^2", "accel_bias_std": "m/s^2",
                        "accel_bias_walk": "m/s^2/sqrt(s)", "kin_pos_noise": "m", "kin_vel_noise": "m/s",
                        "roll_tolerance": "m", "touchdown_force": "N", "touchdown_height": "m", "observer_gain": "1/s",
                        "filter_sensors": "", "joint_accel_noise": "rad/s^2", "gyro_bias_walk": "rad/s/sqrt(s)"},
    "ActuatorConfig": {"torque_noise_std": "N m", "motor_strength": "1", "arm_kp": _GAIN_KP, "arm_kd": _GAIN_KD,
                       "arm_pose": "rad", "arm_torque_limit": "N m",
                       "kp_factor": "1", "kd_factor": "1"},
    "StandConfig": {"kp": _GAIN_KP, "kd": _GAIN_KD},
    "WalkerConfig": {"com_height": "m", "shift_time": "s", "replan_period": "ticks (1 ms)",
                     "wbc_period": "ticks (1 ms)", "speed_bias_max": "m/s", "stand_com_offset_x": "m",
                     "path_correction_max": "m/s", "late_touchdown_s": "s",
                     "cmp_offset_gain": "1", "cmp_fit_delay": "s", "swing_pitch_compensation": "",
                     "land_at_planned_time": "", "step_up_height": "m", "touchdown_block": "m",
                     "ground_slope_memory": "steps", "ground_slope_max_deg": "deg", "slip_sigma": "1",
                     "slip_min_duration": "s", "slip_settle": "s", "slip_noise_sigma": "1", "*": "1"},
    "LibraryTrackingConfig": {"directory": "", "posture_weight": "1", "stance_posture_weight": "1",
                              "com_z_weight": "1", "posture_kp": _TASK_KP, "posture_kd": _TASK_KD,
                              "foot_separation": "m", "com_height": "m", "step_time": "s",
                              "step_time_margin": "s", "rise_time": "s", "speed_resolution": "m/s",
                              "speed_gain": "1", "speed_bias_max": "m/s",
                              "roll_kp": _TASK_KP, "roll_kd": _TASK_KD},
    "StepPlannerConfig": {"z_com": "m", "gravity": "m/s^2", "step_time": "s", "step_time_min": "s",
                          "step_time_max": "s", "foot_separation": "m", "reach_x": "m", "lateral_min": "m",
                          "lateral_max": "m", "max_step_yaw": "rad", "freeze_time": "s", "*": "1"},
    "SwingConfig": {"apex_height": "m", "apex_time": "s", "touchdown_depth": "m", "late_descent_speed": "m/s", "search_speed": "m/s", "search_accel": "m/s^2",
                    "min_horizon": "s"},
    "WBCConfig": {"k_damping": "1/s", "com_kp": _TASK_KP, "com_kd": _TASK_KD, "base_kp": _TASK_KP,
                  "base_kd": _TASK_KD, "swing_kp": _TASK_KP, "swing_kd": _TASK_KD, "swing_rot_kp": _TASK_KP,
                  "swing_rot_kd": _TASK_KD, "posture_kp": _TASK_KP, "posture_kd": _TASK_KD, "arm_kp": _TASK_KP,
                  "arm_kd": _TASK_KD, "fz_min": "N", "fz_max": "N", "motor_peak": "N m",
                  "solver_max_iter": "iterations", "timing_window": "ticks", "*": "1"},
    "JointFeedbackConfig": {"kp": _GAIN_KP, "kd": _GAIN_KD, "leak": "1", "dt": "s"},
    "PolicySettings": {"action_scale": "rad", "default_pose": "rad", "kp": _GAIN_KP, "kd": _GAIN_KD,
                       "action_clip": "1", "decimation": "ticks (1 ms)", "command": "m/s, m/s, rad/s"},
    "EnvConfig": {"num_envs": "1", "decimation": "ticks (1 ms)", "physics_dt": "s", "action_scale": "rad",
                  "action_clip": "1", "critic_history": "frames", "physics_threads": "1", "seed": "1",
                  "physics_step_ms": "ms"},
    "RandomizationConfig": {"friction": "1", "restitution": "1", "motor_strength": "1", "armature": "kg m^2",
                            "kp_factor": "1", "kd_factor": "1", "obs_noise_q": "rad", "obs_noise_qdot": "rad/s",
                            "obs_noise_gyro": "rad/s", "obs_noise_euler": "rad"},
    "CommandConfig": {"vx": "m/s", "vy": "m/s", "yaw_rate": "rad/s"},
    "RewardConfig": {"scales": "1", "tracking_sigma": "1", "low_speed_command_min": "m/s"},
    "CostConfig": {"limits": "J (in the estimate's units)", "window": "episodes", "*": "1"},
    "RunnerConfig": {"num_steps_per_env": "steps", "save_interval": "iterations", "episode_window": "episodes",
                     "actor_hidden": "units", "critic_hidden": "units", "init_std": "1",
                     "update_threads": "1"},
    "ViewConfig": {"fps": "Hz", "speed": "1", "force_scale": "m/N", "push_scale": "m/N", "lip_height": "m"},
    # the learning algorithm's parts are dimensionless throughout
    "PPOConfig": {"*": "1"}, "MirrorConfig": {"*": "1"}, "MultiplierConfig": {"*": "1"},
    "ShapingConfig": {"*": "1"}, "P3OConfig": {"*": "1"}, "IPOConfig": {"*": "1"}, "CRPOConfig": {"*": "1"},
    "WarmStartConfig": {"critic_warmup_iterations": "iterations", "bc_decay_iterations": "iterations",
                        "bc_weight": "1"},
}

#: fields the command line owns (set by its own options), left out of the sections
CLI_OWNED = {"RunnerConfig": ("out_dir", "progress")}


def unit_of(cls_name: str, name: str, value) -> str:
    """The unit of a field; '' for text, true/false and observation-spec fields."""
    if isinstance(value, (bool, str)) or hasattr(value, "terms"):
        return ""
    table = UNITS.get(cls_name, {})
    if name in table:
        return table[name]
    for suffix, unit in SUFFIX_UNITS:
        if name.endswith(suffix):
            return unit
    return table.get("*", "?")


def _num(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def _bound(text: str) -> str:
    x = _num(text)
    return text if x is None or not math.isfinite(x) else f"{x:g}"


def _interval(message: str, name: str) -> str | None:
    """The accepted interval a refusal message states (the one after the field's name where several)."""
    m = re.search(r"satisfy (\S+) <= low <= high <= (\S+)", message)
    if m:
        return f"[{_bound(m.group(1))}, {_bound(m.group(2))}], low <= high"
    found = []
    for m in re.finditer(r"([\[(])\s*([-+\w.]+)\s*,\s*([-+\w.]+)\s*([\])])", message):
        lo, hi = _num(m.group(2)), _num(m.group(3))
        if lo is None or hi is None or FAR in (abs(lo), abs(hi)):
            continue
        found.append((m.start(), f"{m.group(1)}{_bound(m.group(2))}, {_bound(m.group(3))}{m.group(4)}"))
    if found:
        at = message.rfind(name)
        after = [text for start, text in found if start > at >= 0]
        return after[0] if after else found[0][1]
    m = re.search(r"(>=|>)\s*([-+\w.]+)", message)
    if m and _num(m.group(2)) is not None:
        return f"{'[' if m.group(1) == '>=' else '('}{_bound(m.group(2))}, inf)"
    if "positive" in message:
        return "(0, inf)"
    return None


def _choices(message: str, probe: str) -> str | None:
    m = re.search(r"one of \(([^)]*)\)|one of \[([^\]]*)\]", message)
    text = (m.group(1) or m.group(2)) if m else message
    words = [w for w in re.findall(r"'([^']*)'", text) if w != probe]
    return "one of " + ", ".join(dict.fromkeys(words)) if words else None


def _refusal(instance, name: str, value) -> str | None:
    """The message with which the dataclass refuses ``name=value``, None if it accepts it."""
    try:
        dataclasses.replace(instance, **{name: value})
    except Exception as exc:  # noqa: BLE001 - any refusal is what we read
        return str(exc)
    return None


def field_range(instance, name: str) -> str:
    """The accepted values of a field as its own validation states them ('any' when unchecked)."""
    value = getattr(instance, name)
    if isinstance(value, bool):
        return "true | false"
    if isinstance(value, str) or hasattr(value, "terms"):  # text, or an observation spec by name
        message = _refusal(instance, name, "?")
        return (_choices(message, "?") if message else None) or ("text" if message is None else "checked")
    if isinstance(value, dict):
        return "mapping"
    if value is None or isinstance(value, (int, float)):
        probes = (FAR, -FAR) if not isinstance(value, int) else (10 ** 9, -10 ** 9)
    elif isinstance(value, tuple) and value and all(isinstance(v, (int, float)) for v in value):
        probes = tuple(tuple(type(v)(p) for v in value) for p in (FAR, -FAR))
    else:
        return "any" if isinstance(value, tuple) and not value else "checked"
    messages = [_refusal(instance, name, p) for p in probes]
    for message in messages:
        if message:
            found = _interval(message, name)
            if found:
                return found
    if not any(messages):
        return "any"
    if isinstance(value, (int, float)) and all(_refusal(instance, name, v) for v in _nearby(value)):
        return f"fixed at {value:g}"
    return "checked"


def _nearby(value):
    return (value + 1, value - 1) if isinstance(value, int) else (value * 1.5 + 0.01, value * 0.5 - 0.01)


def _show_value(value) -> str:
    if hasattr(value, "terms") and hasattr(value, "name"):
        return str(value.name)
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, tuple):
        if len(value) > 6:
            return "[" + ", ".join(_show_value(v) for v in value[:4]) + f", ... ({len(value)} values)]"
        return "[" + ", ".join(_show_value(v) for v in value) + "]"
    if isinstance(value, dict):
        items = [f"{k}: {_show_value(v)}" for k, v in value.items()]
        return "{" + ", ".join(items[:2]) + (f", ... ({len(items)} entries)" if len(items) > 2 else "") + "}"
    if value is None:
        return "null"
    return str(value).lower() if isinstance(value, bool) else str(value)


def field_rows(instance, prefix: str) -> list[dict]:
    """One row per leaf field: path, default, unit, range (nested dataclasses flattened)."""
    cls_name = type(instance).__name__
    owned = CLI_OWNED.get(cls_name, ())
    rows = []
    for f in dataclasses.fields(instance):
        if not f.init or f.name in owned:
            continue
        value = getattr(instance, f.name)
        path = f"{prefix}.{f.name}"
        if dataclasses.is_dataclass(value) and not hasattr(value, "terms"):
            rows += field_rows(value, path)
            continue
        rows.append({"field": path, "default": _show_value(value), "unit": unit_of(cls_name, f.name, value),
                     "range": field_range(instance, f.name)})
    return rows


# --- the sections ---------------------------------------------------------------------------------

def sections(controller: str | None = None, algo: str = "ppo_lag") -> list[tuple[str, str, object]]:
    """(section path, what reads it, default instance) of every section, or of one controller's."""
    from eco_mpc.actuator import ActuatorConfig
    from eco_mpc.registry import controller_kind, settings_class
    from eco_mpc.simulator import SimConfig
    from eco_mpc.viz.track import ViewConfig
    from rl_bridge.env.config import EnvConfig

    run = "stand, walk, bench"
    kinds = ("stand", "mpc", "policy") if controller is None else (controller_kind(controller),)
    if "py" in kinds:
        raise ValueError("a py:MODULE:FACTORY controller takes its factory's keyword arguments; see its docs")
    out = [("sim", run, SimConfig()), ("actuator", run, ActuatorConfig())]
    out += [("controller", f"{run} with the {k} controller", settings_class(k)()) for k in kinds]
    if controller is None:
        out.append(("env", "train, train-search", EnvConfig()))
        try:  # the trainer's own sections need torch (the [rl] extra)
            from rl_bridge.algorithms import default_config
            from rl_bridge.runners.on_policy import RunnerConfig

            out += [("algorithm", f"train, train-search (--algo {algo})", default_config(algo)),
                    ("runner", "train, train-search", RunnerConfig())]
        except ImportError:
            pass
        out.append(("view", "view", ViewConfig()))
    return out


def _effective(name: str, default, values: dict):
    from eco_mpc.config import build

    return build(type(default), values.get(name), name, base=default) if name in values else default


def show(controller: str | None = None, section: str | None = None, algo: str = "ppo_lag",
         config_path=None, overrides=(), as_json: bool = False) -> str:
    """The field table (or JSON list). With a config file or overrides every section named there is
    validated and a 'value' column shows the values a command would use."""
    from eco_mpc.config import load_sections

    known = ("sim", "actuator", "controller", "env", "algorithm", "runner", "view")
    values = load_sections(config_path, list(overrides or ()), known) if (config_path or overrides) else {}
    if "controller" in values and controller is None:
        controller = "mpc"  # a controller section is read by one kind: walk's default unless named
    listed = sections(controller, algo)
    if values and controller is not None and not any(n == "env" for n, _, _ in listed):
        listed += [s for s in sections(None, algo) if s[0] in ("env", "algorithm", "runner", "view")]
    rows = []
    for name, readers, default in listed:
        effective = _effective(name, default, values)
        section_rows = field_rows(default, name)
        if effective is not default:
            for row, eff in zip(section_rows, field_rows(effective, name)):
                row["value"] = eff["default"]
        for row in section_rows:
            row["read_by"] = readers
        rows += section_rows
    if section:
        rows = [r for r in rows if r["field"] == section or r["field"].startswith(section + ".")]
        if not rows:
            raise ValueError(f"--section {section!r} matches no field; sections: {', '.join(known)}")
    if as_json:
        return json.dumps(rows)
    return _table(rows, with_value=bool(values))


def _table(rows: list[dict], with_value: bool) -> str:
    cols = ["field", "default"] + (["value"] if with_value else []) + ["unit", "range"]
    widths = {c: min(48, max(len(c), *(len(str(r.get(c, ""))) for r in rows))) for c in cols}
    lines, readers = [], None
    for r in rows:
        if r["read_by"] != readers:
            readers = r["read_by"]
            top = r["field"].split(".")[0]
            lines += ["", f"# {top}: read by {readers}",
                      "  ".join(c.ljust(widths[c]) for c in cols).rstrip()]
        lines.append("  ".join(str(r.get(c, "")).ljust(widths[c]) for c in cols).rstrip())
    lines += ["", "Set any field with --config FILE.yaml (sections as above) and --set SECTION.FIELD=VALUE; "
              "lists as [a, b] or a,b.", "Units: '1' dimensionless; ranges as the checks state them "
              "(at the other fields' defaults)."]
    return "\n".join(lines).lstrip("\n")
