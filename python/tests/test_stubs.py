"""The type stubs describe the native module as built: every public name, and no other."""

import ast
import pathlib

import semgrasp
from semgrasp import _native

STUB = pathlib.Path(semgrasp.__file__).with_name("_native.pyi")


def stub_names():
    tree = ast.parse(STUB.read_text())
    names = {}
    for node in tree.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            members = {n.name for n in node.body if isinstance(n, ast.FunctionDef)} if isinstance(node, ast.ClassDef) else set()
            names[node.name] = members
        elif isinstance(node, ast.AnnAssign):
            names[node.target.id] = set()
    return names


def test_the_stubs_name_every_native_function_class_and_method():
    stubs = stub_names()
    native = {n for n in dir(_native) if not n.startswith("_") or n == "__version__"}
    assert set(stubs) == native
    for cls in ["Object", "Hand", "Store"]:
        methods = {m for m in dir(getattr(_native, cls)) if not m.startswith("_")}
        assert stubs[cls] == methods, cls


def test_the_package_is_typed_and_documented():
    assert STUB.with_name("py.typed").is_file()
    for name in semgrasp.__all__:
        obj = getattr(semgrasp, name)
        if callable(obj):
            assert obj.__doc__, name
