"""One configuration path for every command: typed dataclasses validate their own ranges; this module
loads their values from a YAML file, applies ``--set section.field=value`` overrides on top and builds
the dataclasses, naming the section and field of any bad value.

Sections per command (``eco-mpc config show`` lists every field with its default, unit and range):

- ``stand``, ``walk``, ``bench energy``, ``bench push``: ``sim``, ``actuator``, ``controller``;
- ``train``, ``train-search``: ``env`` (including ``env.randomization``, ``env.disturbances``,
  ``env.commands`` and ``env.rewards``), ``algorithm`` and ``runner``;
- ``view``: ``view``.

Order: built-in defaults, then the command's flags, then the YAML file, then ``--set`` (later wins). A
field given both by a flag and by the file or ``--set`` is refused, so that nothing is overridden
silently.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from pathlib import Path

import yaml


class ConfigError(ValueError):
    """A configuration file or override names an unknown field or a bad value."""


RUN_SECTIONS = ("sim", "actuator", "controller")
TRAIN_SECTIONS = ("env", "algorithm", "runner")
VIEW_SECTIONS = ("view",)


def _is_union(annotation) -> bool:
    return typing.get_origin(annotation) in (typing.Union, types.UnionType)


def _coerce(value, annotation, where: str):
    """``value`` (as YAML or --set gave it) converted to ``annotation``; ConfigError naming ``where``."""
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if annotation is float:
        if isinstance(value, bool) or isinstance(value, (dict, list, tuple)):
            raise ConfigError(f"{where}: expected a number, got {value!r}")
        try:
            return float(value)
        except (TypeError, ValueError):
            raise ConfigError(f"{where}: expected a number, got {value!r}") from None
    if annotation is int:
        if isinstance(value, bool) or isinstance(value, (dict, list, tuple)):
            raise ConfigError(f"{where}: expected an integer, got {value!r}")
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise ConfigError(f"{where}: expected an integer, got {value!r}") from None
        if not number.is_integer():
            raise ConfigError(f"{where}: expected an integer, got {value!r}")
        return int(number)
    if annotation is bool:
        if isinstance(value, str):
            if value.lower() in ("1", "true", "yes", "on"):
                return True
            if value.lower() in ("0", "false", "no", "off"):
                return False
        elif isinstance(value, (bool, int)) and value in (0, 1):
            return bool(value)
        raise ConfigError(f"{where}: expected true or false, got {value!r}")
    if annotation is str:
        if isinstance(value, (dict, list, tuple)) or value is None:
            raise ConfigError(f"{where}: expected a text value, got {value!r}")
        return str(value)
    if annotation is dict or origin is dict:
        if not isinstance(value, dict):
            raise ConfigError(f"{where}: expected a mapping of names to values, got {value!r}")
        return dict(value)
    if annotation is tuple or origin is tuple:
        if isinstance(value, str):
            value = [yaml.safe_load(v) for v in value.split(",") if v.strip()]
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}: expected a list such as [1, 2], got {value!r}")
        if not args:
            return tuple(value)
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(v, args[0], f"{where}[{i}]") for i, v in enumerate(value))
        if len(value) != len(args):
            raise ConfigError(f"{where}: expected {len(args)} values, got {len(value)} ({value!r})")
        return tuple(_coerce(v, a, f"{where}[{i}]") for i, (v, a) in enumerate(zip(value, args)))
    if _is_union(annotation):
        if value is None or (isinstance(value, str) and value.lower() in ("none", "null")):
            if type(None) in args:
                return None
        errors = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return _coerce(value, arg, where)
            except ConfigError as exc:
                errors.append(str(exc).split(": ", 1)[-1])
        raise ConfigError(f"{where}: {'; or '.join(errors) or f'cannot read {value!r}'}")
    return value


def check_ranges(obj, ranges) -> None:
    """Raise ValueError naming ``Class.field=value`` and the range for the first field of ``obj``
    outside its closed range; ``ranges`` is an iterable of (field, lo, hi)."""
    for name, lo, hi in ranges:
        v = getattr(obj, name)
        if not (lo <= v <= hi):
            raise ValueError(f"{type(obj).__name__}.{name}={v} is outside [{lo}, {hi}]")


def check_range_pair(name: str, value, low: float, high: float) -> tuple[float, float]:
    """``value`` as a ``(lo, hi)`` float pair with ``low <= lo <= hi <= high``; ValueError otherwise."""
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (low, high), got {value!r}") from None
    if not (low <= lo <= hi <= high):
        raise ValueError(f"{name}={value!r} must satisfy {low} <= low <= high <= {high}")
    return lo, hi


def check_scalar(name: str, value, low: float, high: float) -> float:
    """``value`` as a float in the closed range [low, high]; ValueError naming ``name`` otherwise."""
    v = float(value)
    if not (low <= v <= high):
        raise ValueError(f"{name}={value!r} is outside [{low}, {high}]")
    return v


def build(cls, values: dict | None, where: str = "", base=None):
    """Instantiate dataclass ``cls`` from a (nested) dict, rejecting unknown keys.

    Fields not given keep the value of ``base`` (an instance of ``cls``) or else the field's own
    default, so a nested section inherits its parent's default and only the named fields change.
    Every error is a ConfigError that starts with the dotted section path (``where``).
    """
    where = where or cls.__name__
    if values is None:
        values = {}
    if not isinstance(values, dict):
        raise ConfigError(f"{where}: expected a section of fields (e.g. --set {where}.FIELD=VALUE or a "
                          f"mapping under '{where}:' in the YAML file), got {values!r}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(values) - set(fields))
    if unknown:
        raise ConfigError(f"{where}: unknown field(s) {unknown}; known: {', '.join(sorted(fields))} "
                          f"(eco-mpc config show lists them)")
    kwargs = {} if base is None else {name: getattr(base, name) for name in fields}
    for name, value in values.items():
        ann = hints[name]
        loc = f"{where}.{name}"
        if dataclasses.is_dataclass(ann):
            nested_base = kwargs.get(name)
            if nested_base is None and fields[name].default_factory is not dataclasses.MISSING:
                nested_base = fields[name].default_factory()
            kwargs[name] = build(ann, value, loc, nested_base)
        else:
            kwargs[name] = _coerce(value, ann, loc)
    try:
        return cls(**kwargs)
    except ConfigError:
        raise
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{where}: {exc}") from exc


def number_list(cast=float, kind: str = "numbers"):
    """An argparse ``type`` for comma-separated numbers of one kind ('integers' or 'numbers'):
    "0.1,0.2" -> (0.1, 0.2); anything else is refused with the text it got."""
    import argparse

    def parse(text: str) -> tuple:
        try:
            values = tuple(cast(v) for v in text.split(",") if v.strip())
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected comma-separated {kind}, got {text!r}") from None
        if not values:
            raise argparse.ArgumentTypeError(f"expected at least one of the {kind}, got {text!r}")
        return values

    return parse


def load_yaml(path: str | Path) -> dict:
    p = Path(path)
    if not p.exists():
        raise ConfigError(f"config file not found: {p}")
    if not p.is_file():
        raise ConfigError(f"config file {p} is not a file")
    try:
        data = yaml.safe_load(p.read_text()) or {}
    except yaml.YAMLError as exc:
        raise ConfigError(f"config file {p} is not valid YAML: {exc}") from exc
    except UnicodeDecodeError:
        raise ConfigError(f"config file {p} is not a text file") from None
    if not isinstance(data, dict):
        raise ConfigError(f"config file {p}: the top level must be a mapping of sections")
    return data


def apply_overrides(values: dict, overrides: list[str]) -> dict:
    """``["actuator.delay_s=0.005", "sim.gyro_noise=0.01"]`` into a nested dict (YAML-typed values)."""
    out = {k: (dict(v) if isinstance(v, dict) else v) for k, v in values.items()}
    for item in overrides or []:
        if "=" not in item:
            raise ConfigError(f"--set expects section.field=value, got {item!r}")
        key, raw = item.split("=", 1)
        parts = [p.strip() for p in key.strip().split(".")]
        if not all(parts):
            raise ConfigError(f"--set {item!r}: expected section.field=value")
        node = out
        for depth, part in enumerate(parts[:-1]):
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                raise ConfigError(f"--set {key}: {'.'.join(parts[:depth + 1])} is a value, not a section")
            node[part] = child = dict(child)
            node = child
        try:
            node[parts[-1]] = yaml.safe_load(raw)
        except yaml.YAMLError:
            node[parts[-1]] = raw
    return out


def load_sections(config_path: str | Path | None, overrides: list[str], known: tuple[str, ...]) -> dict:
    """A command's configuration: a YAML file (optional), then ``--set`` overrides. An unknown section,
    or a section that is not a mapping of fields, is refused."""
    values = load_yaml(config_path) if config_path else {}
    values = apply_overrides(values, overrides)
    unknown = sorted(set(values) - set(known))
    if unknown:
        raise ConfigError(f"unknown config section(s) {unknown}; this command knows: {', '.join(known)}")
    for name, section in values.items():
        if section is not None and not isinstance(section, dict):
            raise ConfigError(f"{name}: expected a section of fields (e.g. --set {name}.FIELD=VALUE), "
                              f"got {section!r}")
    return {k: (v or {}) for k, v in values.items()}


def load_run_sections(config_path: str | Path | None, overrides: list[str]) -> dict:
    """The sections of the run commands (sim, actuator, controller)."""
    return load_sections(config_path, overrides, RUN_SECTIONS)


def help_formatter():
    """An argparse formatter that keeps descriptions as written and appends each option's default."""
    import argparse

    class HelpFormatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
        def _get_help_string(self, action):
            text = action.help or ""
            if ("default" in text or not action.option_strings
                    or action.default in (None, False, argparse.SUPPRESS, [])):
                return text
            return text + " (default: %(default)s)"

    return HelpFormatter


def command_parser_class():
    """The ArgumentParser of the command line: every (sub-)command's --help shows the defaults."""
    import argparse

    class CommandParser(argparse.ArgumentParser):
        def __init__(self, *args, **kwargs):
            kwargs.setdefault("formatter_class", help_formatter())
            super().__init__(*args, **kwargs)

    return CommandParser


def add_config_options(parser, sections: tuple[str, ...], example: str) -> None:
    """``--config FILE.yaml`` and ``--set section.field=value`` for a command with these sections."""
    parser.add_argument("--config", default=None, metavar="FILE.yaml",
                        help=f"YAML file with sections {', '.join(sections)} (eco-mpc config show lists "
                             f"every field)")
    parser.add_argument("--set", action="append", default=[], metavar="SECTION.FIELD=VALUE",
                        help=f"override one field after the file, e.g. --set {example}; repeatable")


def has_path(values: dict, path: str) -> bool:
    node = values
    for part in path.split("."):
        if not isinstance(node, dict) or part not in node:
            return False
        node = node[part]
    return True


def check_flag_conflicts(values: dict, args, flag_fields: dict[str, str], defaults: dict) -> None:
    """Refuse a field set both by a command-line flag (one not at its default) and by the file or --set."""
    for dest, path in flag_fields.items():
        if has_path(values, path) and getattr(args, dest, None) != defaults.get(dest):
            raise ConfigError(f"{path} is given twice, by --{dest.replace('_', '-')} and by --config/--set; "
                              f"give it once")
