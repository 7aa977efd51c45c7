"""The type stubs list what the module has, and every public name has a docstring."""
import ast
import inspect
from pathlib import Path

import starfix
import starfix.nav

PACKAGE = Path(starfix.__file__).parent


def stub_names(path):
    """Top-level names of a .pyi file, with the members of each class."""
    tree = ast.parse(path.read_text())
    names = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            names[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef) and not n.name.startswith("_")}
        elif isinstance(node, ast.FunctionDef):
            names[node.name] = None
    return names


def public_members(cls):
    return {n for n in dir(cls) if not n.startswith("_")}


def check(module, stub):
    names = stub_names(PACKAGE / stub)
    exported = {n for n in module.__all__ if not inspect.ismodule(getattr(module, n))}
    assert set(names) == exported, f"{stub}: stubbed {sorted(set(names) ^ exported)} differ from {module.__name__}"
    for name, members in names.items():
        obj = getattr(module, name)
        assert (obj.__doc__ or "").strip(), f"{module.__name__}.{name} has no docstring"
        if members is None:
            continue
        assert members == public_members(obj), f"{stub}: {name} members differ: {sorted(members ^ public_members(obj))}"
        for member in members:
            assert (getattr(obj, member).__doc__ or "").strip(), f"{name}.{member} has no docstring"


def test_package_stub():
    check(starfix, "__init__.pyi")


def test_nav_stub():
    check(starfix.nav, "nav.pyi")
    assert starfix.nav.__doc__ and starfix.__doc__
