"""The private base classes of `_core.pyi` exist only in the stub (they factor what several
runtime classes share); stubtest does not look at what a class inherits from them, so this test
does: every member a public class gets from a stub-only base is on the runtime class."""

import ast
from pathlib import Path

import quadctl._core as core

# The stub as installed next to the extension (what a type checker of the user reads).
STUB = Path(core.__file__).with_name("_core.pyi")


def _base_name(node: ast.expr) -> str | None:
    """`_Thrust[float]` -> `_Thrust`, `_Pose` -> `_Pose`; None for anything else."""
    if isinstance(node, ast.Subscript):
        node = node.value
    return node.id if isinstance(node, ast.Name) else None


def _classes() -> dict[str, ast.ClassDef]:
    tree = ast.parse(STUB.read_text())
    return {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}


def _inherited(cls: ast.ClassDef, classes: dict[str, ast.ClassDef]) -> set[str]:
    """The members `cls` gets from its stub-only (private) bases, transitively."""
    out: set[str] = set()
    for base in cls.bases:
        name = _base_name(base)
        if name is None or not name.startswith("_") or name not in classes:
            continue
        parent = classes[name]
        out |= {n.name for n in parent.body if isinstance(n, ast.FunctionDef)}
        out |= _inherited(parent, classes)
    return out


def test_every_member_of_a_stub_only_base_is_on_the_runtime_class() -> None:
    classes = _classes()
    checked = 0
    for name, cls in classes.items():
        if name.startswith("_") or not hasattr(core, name):
            continue
        runtime = getattr(core, name)
        for member in sorted(_inherited(cls, classes)):
            assert hasattr(runtime, member), f"{name}.{member} is in the stub (from a base) but not at runtime"
            checked += 1
    # State, PlantState, Reference, Wrench, Command, SimResult and the frozen classes.
    assert checked > 60
