"""Typed configuration: dataclasses validate their own ranges; this module loads them from YAML and
applies ``--set section.field=value`` overrides from the command line."""

from __future__ import annotations

import dataclasses
import typing
from pathlib import Path

import yaml


class ConfigError(ValueError):
    """A configuration file or override names an unknown field or a bad value."""


def _coerce(value, annotation, where: str):
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if annotation in (float, "float"):
        return float(value)
    if annotation in (int, "int"):
        if isinstance(value, float) and not value.is_integer():
            raise ConfigError(f"{where}: expected an integer, got {value}")
        return int(value)
    if annotation in (bool, "bool"):
        if isinstance(value, str):
            if value.lower() in ("1", "true", "yes", "on"):
                return True
            if value.lower() in ("0", "false", "no", "off"):
                return False
            raise ConfigError(f"{where}: expected true/false, got {value!r}")
        return bool(value)
    if annotation in (str, "str"):
        return str(value)
    if origin is tuple or annotation in (tuple, "tuple"):
        return tuple(value)
    if origin is typing.Union or str(origin) == "<class 'types.UnionType'>":
        if value is None or (isinstance(value, str) and value.lower() in ("none", "null")):
            return None
        for arg in args:
            if arg is type(None):
                continue
            try:
                return _coerce(value, arg, where)
            except (ConfigError, ValueError, TypeError):
                continue
        raise ConfigError(f"{where}: cannot read {value!r} as {annotation}")
    return value


def check_ranges(obj, ranges) -> None:
    """Raise ValueError naming ``Class.field=value`` and the range for the first field of ``obj``
    outside its closed range; ``ranges`` is an iterable of (field, lo, hi)."""
    for name, lo, hi in ranges:
        v = getattr(obj, name)
        if not (lo <= v <= hi):
            raise ValueError(f"{type(obj).__name__}.{name}={v} is outside [{lo}, {hi}]")


def build(cls, values: dict | None, where: str = "", base=None):
    """Instantiate dataclass ``cls`` from a (nested) dict, rejecting unknown keys.

    Fields not given keep the value of ``base`` (an instance of ``cls``) or else the field's own
    default, so a nested section inherits its parent's default and only the named fields change.
    """
    values = dict(values or {})
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - set(fields))
    if unknown:
        raise ConfigError(f"{where or cls.__name__}: unknown field(s) {unknown}; known: {sorted(fields)}")
    kwargs = {} if base is None else {name: getattr(base, name) for name in fields if fields[name].init}
    for name, value in values.items():
        ann = hints[name]
        loc = f"{where or cls.__name__}.{name}"
        if dataclasses.is_dataclass(ann):
            nested_base = kwargs.get(name)
            if nested_base is None and fields[name].default_factory is not dataclasses.MISSING:
                nested_base = fields[name].default_factory()
            kwargs[name] = build(ann, value, loc, nested_base)
        else:
            try:
                kwargs[name] = _coerce(value, ann, loc)
            except (TypeError, ValueError) as exc:
                raise ConfigError(f"{loc}: {exc}") from exc
    try:
        return cls(**kwargs)
    except ValueError as exc:
        raise ConfigError(str(exc)) from exc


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
    try:
        data = yaml.safe_load(p.read_text()) or {}
    except yaml.YAMLError as exc:
        raise ConfigError(f"config file {p} is not valid YAML: {exc}") from exc
    if not isinstance(data, dict):
        raise ConfigError(f"config file {p}: the top level must be a mapping")
    return data


def apply_overrides(values: dict, overrides: list[str]) -> dict:
    """``["actuator.delay_s=0.005", "sim.gyro_noise=0.01"]`` into a nested dict (YAML-typed values)."""
    out = {k: (dict(v) if isinstance(v, dict) else v) for k, v in values.items()}
    for item in overrides or []:
        if "=" not in item:
            raise ConfigError(f"--set expects key=value, got {item!r}")
        key, raw = item.split("=", 1)
        parts = key.strip().split(".")
        node = out
        for part in parts[:-1]:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ConfigError(f"--set {key}: {part} is not a section")
        node[parts[-1]] = yaml.safe_load(raw)
    return out


RUN_SECTIONS = ("sim", "actuator", "controller")


def load_run_sections(config_path: str | Path | None, overrides: list[str]) -> dict:
    """The run configuration of the CLI: a YAML file (optional) with sections sim, actuator and
    controller, then ``--set`` overrides; an unknown section is refused."""
    values = load_yaml(config_path) if config_path else {}
    values = apply_overrides(values, overrides)
    unknown = sorted(set(values) - set(RUN_SECTIONS))
    if unknown:
        raise ConfigError(f"unknown config section(s) {unknown}; known: {', '.join(RUN_SECTIONS)}")
    return values
