"""The shipped type stub describes the module it ships with (regenerate: make stubs)."""

import ast
import re
from pathlib import Path

import pytest

import dvf_rt
from dvf_rt import core

STUB = ast.parse(Path(dvf_rt.__file__).with_name("core.pyi").read_text())


def stub_params(fn: ast.FunctionDef) -> list[str]:
    names = [a.arg for a in fn.args.posonlyargs + fn.args.args + fn.args.kwonlyargs]
    return [n for n in names if n != "self"]


def runtime_params(obj, name: str) -> list[list[str]]:
    """Parameter names of each overload, from pybind11's signature lines in the docstring."""
    doc = obj.__doc__ or ""
    out = []
    for line in doc.splitlines():
        m = re.match(rf"^\s*(?:\d+\.\s*)?{re.escape(name)}\((.*)\)\s*->", line)
        if not m:
            continue
        depth, arg, args = 0, "", []
        for ch in m.group(1):
            depth += ch in "([{"
            depth -= ch in ")]}"
            if ch == "," and depth == 0:
                args.append(arg)
                arg = ""
            else:
                arg += ch
        args.append(arg)
        names = [a.split(":")[0].split("=")[0].strip() for a in args if a.strip()]
        out.append([n for n in names if n not in ("self", "*", "/")])
    return out


def stub_functions():
    for node in STUB.body:
        if isinstance(node, ast.FunctionDef):
            yield node.name, getattr(core, node.name, None), node
        elif isinstance(node, ast.ClassDef):
            cls = getattr(core, node.name, None)
            for item in node.body:
                if isinstance(item, ast.FunctionDef) and not item.decorator_list:
                    method = getattr(cls, item.name, None) if cls else None
                    yield f"{node.name}.{item.name}", method, item


def test_stub_names_match_the_module():
    names = {n.name for n in STUB.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    names |= {n.target.id for n in STUB.body if isinstance(n, ast.AnnAssign)} - {
        "__all__",
        "__version__",
    }
    public = {n for n in dir(core) if not n.startswith("_")}
    assert names == public


@pytest.mark.parametrize("qualname, obj, node", list(stub_functions()), ids=lambda x: str(x))
def test_stub_signatures_match_the_module(qualname, obj, node):
    assert obj is not None, f"{qualname} is in the stub but not in the module"
    overloads = runtime_params(obj, node.name)
    if not overloads:  # a plain Python attribute (e.g. inherited from object)
        pytest.skip(f"{qualname}: no pybind11 signature")
    assert stub_params(node) in overloads, (qualname, stub_params(node), overloads)
