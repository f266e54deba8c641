"""The package dependency rules of docs/ARCHITECTURE.md ("Dependency rules"), checked on every import
statement of ``roboassist_vla`` (module-level and function-local alike, read with ``ast``).

Each package may import only the packages listed for it. An import that breaks a rule and cannot be fixed
at once is listed by file in :data:`KNOWN_VIOLATIONS` (empty today); the test fails on a new violation,
and also once a listed one is gone, so that the list stays true.
"""

from __future__ import annotations

import ast
from pathlib import Path

import roboassist_vla

ROOT = Path(roboassist_vla.__file__).parent
LEAVES = {"errors", "paths", "wheel_assets"}

# Package -> the project packages it may import (beside itself and the leaves).
# fmt: off
ALLOWED: dict[str, set[str]] = {
    "safety": set(),  # the most trusted code: pure, imports nothing of ours
    "planner": set(),  # pure Python: the agent runs on symbols
    "sim": {"safety"},  # the scene's regions are the safety layer's own shapes
    "control": {"sim"},
    "grasping": {"control", "sim"},  # how each object class is held: below the envs' held starts
    "envs": {"control", "grasping", "sim"},
    "policies": {"envs", "sim"},
    "training": {"policies"},
    "perception": {"envs", "sim", "safety"},
    "teleoperators": {"robots"},
    "robots": {"control", "envs", "teleoperators"},
    "data": {"control", "envs", "grasping", "sim", "robots", "teleoperators"},
    "viz": {"sim", "data", "envs"},
    "runtime": {"control", "data", "envs", "grasping", "perception", "planner", "policies", "safety", "sim",
                "viz"},
    "eval": {"control", "data", "envs", "grasping", "perception", "planner", "policies", "runtime", "safety",
             "sim"},
}
# fmt: on
# (file relative to the package root, imported package) that break a rule today: none. A break that
# cannot be fixed at once is listed here with the reason, and the test fails once it is gone.
KNOWN_VIOLATIONS: set[tuple[str, str]] = set()


def project_imports(path: Path) -> set[str]:
    """The top-level ``roboassist_vla`` packages ``path`` imports (absolute imports; the project uses no
    relative ones)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        names = []
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        found |= {n.split(".")[1] for n in names if n.startswith("roboassist_vla.")}
    return found


def violations() -> set[tuple[str, str]]:
    out = set()
    for path in ROOT.rglob("*.py"):
        rel = path.relative_to(ROOT)
        if len(rel.parts) < 2 or rel.parts[0] not in ALLOWED:
            continue  # top-level modules and the entry points (scripts) may import anything
        package = rel.parts[0]
        for target in project_imports(path) - {package} - LEAVES - ALLOWED[package]:
            out.add((rel.as_posix(), target))
    return out


def test_every_package_imports_only_what_its_rule_allows():
    new = violations() - KNOWN_VIOLATIONS
    assert not new, f"imports that break docs/ARCHITECTURE.md's dependency rules: {sorted(new)}"


def test_the_known_violations_are_still_there():
    gone = KNOWN_VIOLATIONS - violations()
    assert not gone, f"fixed: remove {sorted(gone)} from KNOWN_VIOLATIONS (and the ARCHITECTURE note)"


def test_every_package_has_a_rule():
    packages = {p.name for p in ROOT.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    assert packages - set(ALLOWED) - {"scripts"} == set()
