"""The type stubs name what the module has, and the package says it is typed."""

import ast
import inspect
import pathlib

import cbf_stack as cs

PACKAGE = pathlib.Path(cs.__file__).parent


def test_stubs_match_the_module():
    tree = ast.parse((PACKAGE / "__init__.pyi").read_text())
    stubbed = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            stubbed[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        elif isinstance(node, ast.FunctionDef):
            stubbed[node.name] = set()
    assert set(stubbed) == set(cs.__all__)
    for name, members in stubbed.items():
        obj = getattr(cs, name)
        for member in members - {"__init__"}:
            assert hasattr(obj, member), f"{name}.{member}"
        if inspect.isclass(obj):
            public = {m for m in dir(obj) if not m.startswith("_")}
            assert public <= members | {"spec"}, f"{name}: {public - members} not in the stubs"
    assert (PACKAGE / "py.typed").exists()
