"""The shipped type stub describes the module it ships with (regenerate: make stubs)."""

import ast
from pathlib import Path

import dvf_rt
from dvf_rt import core


def test_stub_names_match_the_module():
    stub = Path(dvf_rt.__file__).with_name("core.pyi")
    tree = ast.parse(stub.read_text())
    names = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    public = {n for n in dir(core) if not n.startswith("_")}
    assert names == public
