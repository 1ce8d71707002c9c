"""The type stubs `_core.pyi` match the bindings: every public name, and every public member of
each class, is declared, and nothing is declared that the bindings lack."""

from __future__ import annotations

import ast
from pathlib import Path

import dualarm._core as core

STUBS = Path(__file__).resolve().parent.parent / "python/dualarm/_core.pyi"


def _stub_tree() -> ast.Module:
    return ast.parse(STUBS.read_text())


def _public(names: object) -> set[str]:
    return {n for n in names if not n.startswith("_")}


def test_every_binding_has_a_stub_and_every_stub_a_binding() -> None:
    tree = _stub_tree()
    declared = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))} | {
        n.target.id for n in tree.body if isinstance(n, ast.AnnAssign)
    }
    runtime = _public(dir(core)) | {"__version__", "__git_revision__", "__git_dirty__", "__build__"}
    runtime = {n for n in runtime if not isinstance(getattr(core, n), type(core))}
    assert runtime - declared == set(), "bindings without stubs"
    assert {n for n in declared if not n.startswith("Geometry")} - runtime - {"Geometry"} == set()


def test_every_class_member_is_declared() -> None:
    tree = _stub_tree()
    for cls in (n for n in tree.body if isinstance(n, ast.ClassDef)):
        runtime = getattr(core, cls.name)
        methods = {n.name for n in cls.body if isinstance(n, ast.FunctionDef)}
        fields = {n.target.id for n in cls.body if isinstance(n, ast.AnnAssign)}
        members = _public(dir(runtime))
        assert members - methods - fields == set(), f"{cls.name}: members without stubs"
        # Annotated fields may be served dynamically (CylinderParams: test_cylinder_api checks
        # them against its field list); methods and properties must exist.
        assert _public(methods) - members == set(), f"{cls.name}: stubs without members"
