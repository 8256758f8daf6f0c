"""The type stubs and docstrings cover the extension module, so that an editor completes and
documents every call."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import rrr3
from rrr3 import _rrr3

STUB = Path(_rrr3.__file__).with_name("_rrr3.pyi")


def stub_names():
    tree = ast.parse(STUB.read_text())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        if isinstance(node, ast.ClassDef):
            members[node.name] = {
                n.name for n in node.body if isinstance(n, ast.FunctionDef)
            }
        if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            top.add(node.target.id)
    return top, members


def public(names):
    return {n for n in names if not n.startswith("_")}


def test_the_stub_is_installed_beside_the_module():
    assert STUB.is_file(), "rrr3/_rrr3.pyi is missing from the installed package"
    assert Path(rrr3.__file__).with_name("py.typed").is_file()


def test_every_public_name_of_the_extension_is_in_the_stub_and_back():
    top, members = stub_names()
    module_names = public(dir(_rrr3))
    assert module_names - top == set(), "in the module, not in the stub"
    assert public(top) - module_names == set(), "in the stub, not in the module"
    for cls_name, stub_members in members.items():
        cls = getattr(_rrr3, cls_name)
        have = public(n for n in dir(cls) if n not in dir(object))
        assert have - stub_members == set(), f"{cls_name}: not in the stub"
        assert public(stub_members) - have == set(), f"{cls_name}: only in the stub"


def test_every_public_call_has_a_docstring():
    for name in public(dir(_rrr3)):
        obj = getattr(_rrr3, name)
        if inspect.isclass(obj):
            assert obj.__doc__, name
            for member in public(n for n in dir(obj) if n not in dir(object)):
                assert getattr(obj, member).__doc__, f"{name}.{member}"
        elif callable(obj):
            assert obj.__doc__, name
    assert rrr3.sweep.__doc__ and rrr3.SingularError.__doc__ and rrr3.UnreachableError.__doc__
