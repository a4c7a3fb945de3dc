"""One spelling per fact (issue 21): no channel name, message code, default or byte offset is
written twice across the C++ and the Python. Each check reads the sources; each fails on the
restatement it names (tests/test_one_spelling.py shows one of each)."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

from dvf_rt import core

ROOT = Path(__file__).resolve().parents[1]
PYTHON = sorted(
    p
    for folder in ("python/dvf_rt", "tests", "scripts")
    for p in (ROOT / folder).rglob("*.py")
    if "lcmtypes" not in p.parts
)
CPP = sorted(p for ext in ("cpp", "hpp") for p in (ROOT / "cpp").rglob(f"*.{ext}"))
CHANNELS_HPP = ROOT / "cpp/include/dvf_rt/common/channels.hpp"


def where(p: Path) -> str:
    return str(p.relative_to(ROOT)) if p.is_relative_to(ROOT) else p.name


def string_constants(path: Path):
    """(line, text) of every string literal in a Python file."""
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            yield node.lineno, node.value


def channel_literals(python: list[Path], cpp: list[Path]) -> list[str]:
    """Where a default channel name is written outside common/channels.hpp."""
    names = {channel for channel, _ in core.CHANNELS.values()}
    found = [
        f"{where(p)}:{line}: {text}"
        for p in python
        for line, text in string_constants(p)
        if text in names
    ]
    for p in cpp:
        if p == CHANNELS_HPP:
            continue
        for k, line in enumerate(p.read_text().splitlines(), 1):
            found += [
                f"{where(p)}:{k}: {m}" for m in re.findall(r'"(DVF_\w+)"', line) if m in names
            ]
    return found


def test_each_default_channel_name_is_written_once():
    assert channel_literals(PYTHON, CPP) == []
    assert len(CPP) > 50 and len(PYTHON) > 80  # the sources were found


def test_the_channel_check_finds_a_restated_name(tmp_path):
    restated = tmp_path / "peer.py"
    restated.write_text('CHANNEL = "DVF_JOINT_STATE"\n')
    header = tmp_path / "tool.cpp"
    header.write_text('const char* c = "DVF_STATUS";\n')
    assert len(channel_literals([restated], [header])) == 2


# A code compared by its number, or a byte offset into an encoded message.
NUMBERED_CODE = re.compile(r"""(\.safety|\["safety"\])(\[[^\]]*\])?\s*[!=]=\s*\d""")
BYTE_OFFSET = re.compile(r"\b(data|raw|msg|message|buf)\[\s*\d+\s*:\s*\d+\s*\]")


def numbered(paths: list[Path]) -> list[str]:
    return [
        f"{where(p)}:{k}: {line.strip()}"
        for p in paths
        for k, line in enumerate(p.read_text().splitlines(), 1)
        if NUMBERED_CODE.search(line) or BYTE_OFFSET.search(line)
    ]


def test_codes_are_named_and_byte_offsets_come_from_the_generated_types():
    assert numbered(PYTHON) == []


def test_the_code_check_finds_a_number_and_an_offset(tmp_path):
    f = tmp_path / "reader.py"
    f.write_text('armed = run["safety"] ' + "== 1\nseq = int.from_bytes(data" + '[16:24], "big")\n')
    assert len(numbered([f])) == 2


def core_defaults() -> dict[str, set]:
    """Every default a bound class exposes, by keyword: {name: {values}}."""
    out: dict[str, set] = {}
    for name in dir(core):
        defaults = getattr(getattr(core, name), "DEFAULTS", None)
        if name.endswith("Config"):  # a configuration struct: its fields' defaults
            made = getattr(core, name)()
            defaults = {k: getattr(made, k) for k in dir(made) if not k.startswith("_")}
        if isinstance(defaults, dict):
            for key, value in defaults.items():
                if isinstance(value, (int, float, str)) and not isinstance(value, bool):
                    out.setdefault(key, set()).add(value)
    return out


def restated_defaults(paths: list[Path], defaults: dict[str, set]) -> list[str]:
    """Literal defaults in Python (keyword defaults, dataclass fields, argparse options) that
    name a core default and repeat its value."""
    found = []

    def check(p, node, name, value):
        # 0 (a seed, an offset) is everyone's default, not the core's fact
        if isinstance(value, ast.Constant) and value.value not in (0, "", None):
            if name in defaults and value.value in defaults[name]:
                found.append(f"{where(p)}:{node.lineno}: {name} = {value.value!r}")

    for p in paths:
        for node in ast.walk(ast.parse(p.read_text(), str(p))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                a = node.args
                positional = a.posonlyargs + a.args
                for arg, value in zip(positional[len(positional) - len(a.defaults) :], a.defaults):
                    check(p, node, arg.arg, value)
                for arg, value in zip(a.kwonlyargs, a.kw_defaults):
                    if value is not None:
                        check(p, node, arg.arg, value)
            elif isinstance(node, ast.ClassDef):
                for item in node.body:
                    if isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name):
                        check(p, item, item.target.id, item.value)
            elif isinstance(node, ast.Call) and getattr(node.func, "attr", "") == "add_argument":
                flags = [a.value for a in node.args if isinstance(a, ast.Constant)]
                long = [f for f in flags if isinstance(f, str) and f.startswith("--")]
                for kw in node.keywords:
                    if kw.arg == "default" and long:
                        check(p, node, long[0][2:].replace("-", "_"), kw.value)
    return found


def test_no_core_default_is_restated_in_python():
    defaults = core_defaults()
    assert {"k_p", "haptic_rate", "quantization", "stiffness", "kind"} <= set(defaults)
    # the oracles state their own parameters: they must not lean on the code they check
    oracle = ROOT / "python/dvf_rt/oracle"
    sources = [
        p for p in PYTHON if p.is_relative_to(ROOT / "python") and not p.is_relative_to(oracle)
    ]
    assert restated_defaults(sources, defaults) == []


def test_the_default_check_finds_a_restated_default(tmp_path):
    f = tmp_path / "peer.py"
    f.write_text(
        "import dataclasses\n"
        "def run(rate, quantization=1e-4):\n    pass\n"
        "@dataclasses.dataclass\nclass S:\n    stiffness: float = 2.0\n"
        "p.add_argument('--haptic-rate', type=float, default=1000.0)\n"
    )
    assert len(restated_defaults([f], core_defaults())) == 3


# The wire layout by the LCM specification, from the .lcm files: an oracle independent of the
# generated code that dvf_rt.wire reads.
SIZES = {"int8_t": 1, "byte": 1, "boolean": 1, "int16_t": 2, "int32_t": 4, "float": 4}
SIZES |= {"int64_t": 8, "double": 8}


def lcm_fields(name: str) -> list[tuple[str, str, str | None]]:
    """(type, name, dimension or None) of each field of lcm_types/NAME.lcm, in order."""
    text = re.sub(r"//[^\n]*", "", (ROOT / f"lcm_types/{name}.lcm").read_text())
    body = text[text.index("{") + 1 : text.rindex("}")]
    out = []
    for decl in body.split(";"):
        decl = decl.strip()
        if not decl or decl.startswith("const"):
            continue
        m = re.fullmatch(r"(\w+)\s+(\w+)((?:\s*\[\s*\w+\s*\])*)", decl)
        assert m, decl
        dims = re.findall(r"\w+", m.group(3))
        out.append((m.group(1), m.group(2), dims[0] if dims else None))
    return out


def spec_offset(name: str, field: str) -> int:
    at = 8  # the fingerprint
    for type_, f, dim in lcm_fields(name):
        if f == field:
            return at
        assert dim is None and type_ in SIZES, f"{name}.{field} is past a variable-size field"
        at += SIZES[type_]
    raise KeyError(field)


def spec_first_length(name: str) -> int | None:
    fields = lcm_fields(name)
    dims = {dim for _, _, dim in fields if dim is not None}
    for type_, f, _ in fields:
        if type_ == "string" or f in dims:
            assert type_ in ("string", "int32_t"), f"{name}.{f}: dvf_rt.wire reads int32 lengths"
            return spec_offset(name, f)
    return None


def test_the_wire_offsets_are_the_lcm_specifications():
    from dvf_rt import lcmtypes
    from dvf_rt.peers.faults import CHANNELS, _templates
    from dvf_rt.wire import field_span, first_length_at

    for name in ("joint_state_t", "environment_t", "status_t", "command_t", "proxy_state_t"):
        cls = getattr(lcmtypes, name)
        for field, width in (("utime", 8), ("seq", 8)):
            if field in cls.__slots__:
                start = spec_offset(name, field)
                assert field_span(cls, field) == (start, start + width), (name, field)
    types = ("joint_state_t", "environment_t", "controller_config_t", "command_t")
    for channel, name in zip(CHANNELS, types):
        make, grow = _templates()[channel]
        assert type(make()).__name__ == name
        assert first_length_at(make, grow) == spec_first_length(name), name


@pytest.mark.parametrize("length", [254, 255])
def test_first_length_at_refuses_a_carry(length):
    from dvf_rt.lcmtypes import joint_state_t
    from dvf_rt.wire import first_length_at

    def make():
        m = joint_state_t()
        m.num_joints, m.position, m.velocity = length, [0.0] * length, [0.0] * length
        return m

    def grow(m):
        m.num_joints += 1
        m.position.append(0.0)
        m.velocity.append(0.0)

    if length == 254:
        assert first_length_at(make, grow) == spec_offset("joint_state_t", "num_joints")
    else:
        with pytest.raises(ValueError, match="at most 254"):
            first_length_at(make, grow)
