"""Mutation testing of the daemon's safety logic (issue 22: the safety machine, the seq gate
and the input arbiter): each mutant is one small change to one line of a C++ source (a
comparison flipped, a boolean operator swapped, a returned boolean negated, a negation
dropped, a counter's increment removed), built into the dev build's test binary and run
against the GoogleTest suites that cover that source. A mutant the suites let pass is a change
nothing checks: either a missing test or an equivalent mutant, to be killed or explained.

    python scripts/mutate.py [--build build/dev] [--write docs/mutation.md]

Every source is restored after each mutant, and the build rebuilt with it at the end, whatever
happens; a mutant that does not compile is counted apart (not killed by a test)."""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# (source, the GoogleTest filter of the suites that cover it)
TARGETS = [
    ("cpp/src/daemon/safety.cpp", "Safety.*:DaemonCore.*"),
    ("cpp/include/dvf_rt/daemon/seq_gate.hpp", "SeqGate.*:DaemonCore.*"),
    ("cpp/src/daemon/input_arbiter.cpp", "InputArbiter.*:DaemonCore.*:Messages.*"),
]
# (name, pattern, replacement): each match is a mutant of its own. Binary operators are matched
# with the spaces clang-format puts around them, which keeps template brackets and -> out.
OPERATORS = [
    ("> to >=", r" > ", " >= "),
    (">= to >", r" >= ", " > "),
    ("< to <=", r" < ", " <= "),
    ("<= to <", r" <= ", " < "),
    ("== to !=", r" == ", " != "),
    ("!= to ==", r" != ", " == "),
    ("&& to ||", r" && ", " || "),
    ("|| to &&", r" \|\| ", " && "),
    ("true to false", r"\breturn true;", "return false;"),
    ("false to true", r"\breturn false;", "return true;"),
    ("! dropped", r"\(!(?=[A-Za-z_(])", "("),
    ("++ removed", r"\+\+(?=[A-Za-z_]\w*[;)])", ""),
]
TIMEOUT = 300  # [s] a mutant's test run (one that loops forever is killed by it)
# Survivors read and found equivalent (no input can tell them from the source):
# (source, line, mutation) -> (the line as it reads, why). An entry whose line no longer reads
# so is not applied: the survivor then shows unexplained.
EQUIVALENT = {
    ("cpp/src/daemon/safety.cpp", 130, "false to true"): (
        "return false;",
        "after a switch whose every case returns (STOPPED returns before it): unreachable",
    ),
    ("cpp/include/dvf_rt/daemon/seq_gate.hpp", 23, "> to >="): (
        "older_ = (older_ > 0 && seq > last_older_) ? older_ + 1 : 1;",
        "older_ is never negative, and at 0 both branches give 1",
    ),
    ("cpp/src/daemon/input_arbiter.cpp", 207, ">= to >"): (
        "if ((count_offset >= 0 && !length_within(data, size, count_offset, max)) ||",
        "every caller passes -1 (no array to bound) or a count's offset past the message's hash "
        "and stamp (16, 24 or 33 bytes): none passes 0",
    ),
}


def code_part(line: str) -> str:
    """The line up to a // comment, string literals blanked (a mutant is made in code only)."""
    line = re.sub(r'"(\\.|[^"\\])*"', lambda m: '"' + " " * (len(m.group()) - 2) + '"', line)
    return line.split("//", 1)[0]


def mutants(text: str):
    """(line number, operator name, mutated text) for every operator's every match in code."""
    lines = text.splitlines(keepends=True)
    for n, line in enumerate(lines):
        code = code_part(line)
        if code.lstrip().startswith(("#", "*")):
            continue
        for name, pattern, replacement in OPERATORS:
            for m in re.finditer(pattern, code):
                mutated = line[: m.start()] + replacement + line[m.end() :]
                yield n + 1, name, "".join(lines[:n] + [mutated] + lines[n + 1 :])


def build(build_dir: Path) -> bool:
    done = subprocess.run(
        ["ninja", "-C", str(build_dir), "dvf_rt_cpp_tests"], capture_output=True, text=True
    )
    return done.returncode == 0


def run_tests(build_dir: Path, gtest_filter: str) -> str:
    """'killed' (a test failed, or the run timed out or crashed) or 'survived'."""
    try:
        done = subprocess.run(
            [str(build_dir / "dvf_rt_cpp_tests"), f"--gtest_filter={gtest_filter}"],
            capture_output=True,
            timeout=TIMEOUT,
        )
    except subprocess.TimeoutExpired:
        return "killed"
    return "survived" if done.returncode == 0 else "killed"


def mutate(build_dir: Path, source: str, gtest_filter: str) -> list:
    """(source, line, mutation, the line unmutated, outcome) of each of source's mutants; the
    source restored after each, whatever happens."""
    path = ROOT / source
    original = path.read_text()
    results = []
    try:
        for line, name, text in mutants(original):
            path.write_text(text)
            outcome = run_tests(build_dir, gtest_filter) if build(build_dir) else "no build"
            path.write_text(original)
            results.append((source, line, name, original.splitlines()[line - 1], outcome))
            print(f"{source}:{line}: {name}: {outcome}", flush=True)
    finally:
        path.write_text(original)
    return results


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--build", default="build/dev", help="a configured build with the tests")
    p.add_argument("--write", default=None, help="the markdown report to write")
    args = p.parse_args()
    build_dir = ROOT / args.build
    if not (build_dir / "build.ninja").exists():
        print(f"mutate.py: {build_dir} is not a configured ninja build", file=sys.stderr)
        return 2
    started = time.monotonic()
    results = []
    try:
        for source, gtest_filter in TARGETS:
            # the build holds the last mutant of the source before: rebuilt unmutated first
            if not build(build_dir) or run_tests(build_dir, gtest_filter) != "survived":
                print(f"mutate.py: unmutated, the build or {gtest_filter} fails", file=sys.stderr)
                return 2
            results += mutate(build_dir, source, gtest_filter)
    finally:
        build(build_dir)
    seconds = time.monotonic() - started
    counts = {k: sum(r[4] == k for r in results) for k in ("killed", "survived", "no build")}
    equivalent = sum(r[4] == "survived" and explained(*r[:4]) is not None for r in results)
    summary = (
        f"{len(results)} mutants: {counts['killed']} killed, {counts['survived']} survived "
        f"({equivalent} of them equivalent, explained), {counts['no build']} not compiling "
        f"({seconds:.0f} s)"
    )
    print(summary)
    if args.write:
        write_report(Path(args.write), results, summary)
    return 0


def explained(source: str, line: int, name: str, code: str) -> str | None:
    """Why a survivor is equivalent, if EQUIVALENT says so of the line as it reads."""
    text, why = EQUIVALENT.get((source, line, name), (None, None))
    return why if text == code.strip() else None


def write_report(path: Path, results, summary: str) -> None:
    def outcome_of(s, n, name, code, outcome):
        why = explained(s, n, name, code) if outcome == "survived" else None
        return f"survived, equivalent: {why}" if why else outcome

    rows = [
        f"| `{s}:{n}` | {name} | `{code.strip().replace('|', '&#124;')}` | "
        f"{outcome_of(s, n, name, code, outcome)} |"
        for s, n, name, code, outcome in results
    ]
    targets = ", ".join(f"`{s}` (`{f}`)" for s, f in TARGETS)
    path.write_text(
        "# Mutation testing of the safety logic\n\n"
        "Written by `python scripts/mutate.py --write docs/mutation.md` on the dev build: "
        "each mutant is one change to one line, built and run against the GoogleTest suites "
        f"that cover its source: {targets}. {summary}.\n\n"
        "A surviving mutant is a change no test notices: a missing check, or an equivalent "
        "mutant (one that changes nothing the code can show); the survivors are listed "
        "first.\n\n"
        "| where | mutation | line | outcome |\n|---|---|---|---|\n"
        + "\n".join(sorted(rows, key=lambda r: ("| survived" not in r, r)))
        + "\n"
    )


if __name__ == "__main__":
    sys.exit(main())
