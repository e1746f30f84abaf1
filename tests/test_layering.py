"""The packages' one-way data flow, read from the sources' import statements (parsed with ast):

    models -> planners -> wbc -> eco_mpc

models imports no other package of the project, planners imports models only, wbc imports models
and planners; none of them imports eco_mpc or rl_bridge. The controllers see the robot only
through what it senses: no module under eco_mpc/controllers imports the simulator.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PROJECT = ("models", "planners", "wbc", "eco_mpc", "rl_bridge", "benchmarks")


def imported_modules(path: Path, root: Path = ROOT) -> set[str]:
    """Every module an ``import`` or ``from ... import`` statement of the file names (absolute;
    relative imports resolved against the file's package under ``root``), at any depth."""
    tree = ast.parse(path.read_text(), filename=str(path))
    package = ".".join(path.relative_to(root).with_suffix("").parts[:-1])
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module
            names.add(module)
            # "from eco_mpc import simulator" imports the module eco_mpc.simulator
            names.update(f"{module}.{alias.name}" for alias in node.names)
    return names


def _sources(package: str) -> list[Path]:
    files = sorted((ROOT / package).rglob("*.py"))
    assert files, f"no sources under {package}/"
    return files


def _top(module: str) -> str:
    return module.split(".")[0]


@pytest.mark.parametrize("package,allowed", [("models", {"models"}), ("planners", {"models", "planners"}),
                                             ("wbc", {"models", "planners", "wbc"})])
def test_library_packages_import_only_what_lies_below_them(package, allowed):
    offenders = {}
    for path in _sources(package):
        bad = {m for m in imported_modules(path) if _top(m) in PROJECT and _top(m) not in allowed}
        if bad:
            offenders[str(path.relative_to(ROOT))] = sorted(bad)
    assert not offenders, f"{package}/ may import only {sorted(allowed)}: {offenders}"


@pytest.mark.parametrize("package", ["wbc", "planners"])
def test_wbc_and_planners_import_neither_the_bench_nor_the_training_code(package):
    for path in _sources(package):
        bad = {m for m in imported_modules(path) if _top(m) in ("eco_mpc", "rl_bridge")}
        assert not bad, f"{path.relative_to(ROOT)} imports {sorted(bad)}"


def test_controllers_never_import_the_simulator():
    for path in _sources("eco_mpc/controllers"):
        bad = {m for m in imported_modules(path) if m == "eco_mpc.simulator" or m.startswith("eco_mpc.simulator.")}
        assert not bad, f"{path.relative_to(ROOT)} imports the simulator"


def test_the_import_reader_sees_every_form(tmp_path):
    """The parser catches plain, from-, relative and function-local imports."""
    probe = tmp_path / "wbc" / "probe.py"
    probe.parent.mkdir()
    probe.write_text("import eco_mpc.actuator\nfrom eco_mpc import simulator\n"
                     "def f():\n    from rl_bridge.env import x\n    from . import tasks\n")
    names = imported_modules(probe, tmp_path)
    assert {"eco_mpc.actuator", "eco_mpc", "eco_mpc.simulator", "rl_bridge.env", "wbc", "wbc.tasks"} <= names
