"""The suite's rows as a terminal table and as docs/benchmarks.md, each with its goal."""

from __future__ import annotations

import datetime
import os
import platform
from pathlib import Path

import numpy as np

# (group, name prefix, baseline prefix) -> (goal text, test on the row)
GOALS = [
    (
        "se3",
        "exp",
        "Pinocchio",
        "within 1.2x of Pinocchio's exp6 (1.5x overall)",
        lambda r: r["ratio"][0] <= 1.2,
    ),
    ("se3", "log", "Pinocchio", "within 1.5x of Pinocchio", lambda r: r["ratio"][0] <= 1.5),
    ("se3", "adjoint", "Pinocchio", "within 1.5x of Pinocchio", lambda r: r["ratio"][0] <= 1.5),
    (
        "dynamics",
        "",
        "KDL",
        "overhead over KDL's own solvers under 10 %",
        lambda r: r["ratio"][0] < 1.10,
    ),
    ("dynamics", "", "Pinocchio", "ratio to Pinocchio reported", None),
    (
        "estimator",
        "solving",
        "the KDL",
        "at most 1.75x the KDL calls it makes",
        lambda r: r["ratio"][0] <= 1.75,
    ),
    (
        "estimator",
        "observer",
        "the sg",
        "at most 1.25x the sg solving sample (issue 27: <= 4 us)",
        lambda r: r["ratio"][0] <= 1.25,
    ),
    (
        "dynamics",
        "momentum",
        "the same by differencing",
        "at most half the differencing it replaces",
        lambda r: r["ratio"][0] <= 0.5,
    ),
    ("reference", "sphere", "hand", "at most 2x a closed form", lambda r: r["ratio"][0] <= 2.0),
    (
        "step",
        "DVF step in its closed loop",
        "hand",
        "reported: the same ratio as the row above once the proxy's step is out (notes)",
        None,
    ),
    ("step", "DVF", "hand", "at most 1.5x a hand-written step", lambda r: r["ratio"][0] <= 1.5),
    (
        "cycle",
        "control tick",
        "numpy",
        "at least 300x faster (100x: issue 14)",
        lambda r: 1 / r["ratio"][0] >= 300,
    ),
    ("cycle", "one 5 ms", "numpy", "", None),
    ("auth", "", "LCM decode", "reported: a 1 kHz stream's cost beside its decode", None),
    (
        "arm",
        "tool pose",
        "KDL",
        "overhead over KDL's own solvers under 10 %",
        lambda r: r["ratio"][0] < 1.10,
    ),
    (
        "arm",
        "joint command",
        "KDL",
        "at most 3x KDL's unbounded solve (the four limits and the SNS on top)",
        lambda r: r["ratio"][0] <= 3.0,
    ),
    ("arm", "", "Pinocchio", "ratio to Pinocchio reported", None),
]


def goal_of(row: dict):
    for group, name, base, text, test in GOALS:
        if (
            row["group"] == group
            and row["name"].startswith(name)
            and row.get("baseline", "").startswith(base)
        ):
            return text, (None if test is None or "ratio" not in row else bool(test(row)))
    return "", None


def fmt_ns(s) -> str:
    m = s[0]
    return f"{m / 1e3:.2f} us" if m >= 1000 else f"{m:.1f} ns"


def fmt_ratio(r) -> str:
    if r is None:
        return ""
    m, lo, hi = r
    if m < 0.1:
        return f"1/{1 / m:.0f} [1/{1 / lo:.0f}, 1/{1 / hi:.0f}]"
    return f"{m:.2f} [{lo:.2f}, {hi:.2f}]"


def timing_lines(rows: list[dict]) -> list[tuple[str, ...]]:
    out = []
    for r in rows:
        goal, ok = goal_of(r)
        verdict = "" if ok is None else ("met" if ok else "NOT met")
        out.append(
            (
                f"{r['group']}: {r['name']}",
                f"{fmt_ns(r['ours_ns'])} [{r['ours_ns'][1]:.0f}, {r['ours_ns'][2]:.0f}] ns",
                r.get("baseline", "") or "-",
                fmt_ns(r["base_ns"]) if "base_ns" in r else "",
                fmt_ratio(r.get("ratio")),
                f"{goal} ({verdict})" if goal and verdict else goal,
            )
        )
    return out


def _us(q) -> str:
    return " / ".join(f"{v:.0f}" for v in q)


def wake_turn_ratios(turns) -> tuple[tuple[float, float], tuple[float, float]]:
    """From rows [ours p50, ours p99, base p50, base p99] per turn: the medians of the p50 and
    p99 ratios ours / base over the turns, and the range of the p99 ratio."""
    t = np.asarray(turns, float)
    r50, r99 = t[:, 0] / t[:, 2], t[:, 1] / t[:, 3]
    return (float(np.median(r50)), float(np.median(r99))), (float(r99.min()), float(r99.max()))


def system_lines(rows: list[dict]) -> list[tuple[str, ...]]:
    out = []
    for r in rows:
        if "ours_us" in r:
            o, b = r["ours_us"], r["base_us"]
            ratio = f"p50 {o[0] / b[0]:.2f}x, p99 {o[1] / b[1]:.2f}x" if b else ""
            if "wake" in r["name"]:
                # judged on the medians over the turns of each turn's ratio; their range said
                goal = "p50 and p99 within 1.2x of cyclictest's, on the median of the turns"
                ok = False
                if b:  # a baseline: its turns too (system.wake_rows)
                    turns = r["turns_us"]
                    (m50, m99), (lo, hi) = wake_turn_ratios(turns)
                    ok = m50 <= 1.2 and m99 <= 1.2
                    ratio = (
                        f"per turn: p50 {m50:.2f}x, p99 {m99:.2f}x [{lo:.2f}, {hi:.2f}] "
                        f"(median [range] of {len(turns)})"
                    )
            else:
                ok = o[0] <= 1.5 * b[0] and o[1] <= 1.5 * b[1]
                goal = "p50 and p99 within 1.5x of the period-batched round trip"
                if "bare_us" in r:
                    ratio += f"; to the bare round trip p50 {o[0] / r['bare_us'][0]:.1f}x"
            out.append(
                (
                    r["name"],
                    _us(o),
                    r["baseline"],
                    _us(b) if b else "",
                    ratio,
                    f"{goal} ({'met' if ok else 'NOT met'})",
                )
            )
        elif "compute_us" in r:
            o, b = r["compute_us"], r["base_compute_us"]
            ok = o[1] <= 1.1 * b[1] + 1.0  # noise: 10 % or 1 us, whichever is more
            out.append(
                (
                    r["name"],
                    f"p50 {o[0]:.1f} / p99 {o[1]:.1f} us",
                    r["baseline"],
                    f"p50 {b[0]:.1f} / p99 {b[1]:.1f} us",
                    f"p50 {o[0] / b[0]:.2f}x, p99 {o[1] / b[1]:.2f}x",
                    f"p99 unchanged: within 10 % or 1 us ({'met' if ok else 'NOT met'})",
                )
            )
        elif "speed" in r:
            ok = r["ok"] and r["speed"] >= 100
            out.append(
                (
                    r["name"],
                    f"{r['seconds']:.1f} s",
                    r["baseline"],
                    "",
                    f"{r['speed']:.0f}x real time",
                    f"at least 100x ({'met' if ok else 'NOT met'})",
                )
            )
        elif "long_us" in r:
            q, n = r["long_us"], r["over_budget"]
            ok = q[2] <= r["budget_us"]
            out.append(
                (
                    r["name"],
                    "p50 {:.0f} / p99 {:.0f} / p99.99 {:.0f} / max {:.0f}".format(*q),
                    r["baseline"],
                    f"{r['budget_us']:.0f}",
                    f"p99.99 {q[2] / r['budget_us']:.2f}x, max {q[3] / r['budget_us']:.1f}x; "
                    f"{n} of {r['ticks']} ticks over",
                    f"p99.99 within the budget ({'met' if ok else 'NOT met'})",
                )
            )
        elif "first_kib" in r:
            growth = r["last_kib"] / r["first_kib"] - 1
            ok = abs(growth) < 0.02
            out.append(
                (
                    r["name"],
                    f"{r['last_kib'] / 1024:.1f} MiB at the end (max {r['max_kib'] / 1024:.1f})",
                    r["baseline"],
                    f"{r['first_kib'] / 1024:.1f} MiB",
                    f"{100 * growth:+.2f} %",
                    f"flat, within 2 % ({'met' if ok else 'NOT met'})",
                )
            )
        elif "speedup" in r:
            ok = r["speedup"] >= 0.8 * r["cores"]
            out.append(
                (
                    r["name"],
                    f"{r['all_s']:.1f} s on {r['cores']} cores",
                    r["baseline"],
                    f"{r['one_s']:.1f} s",
                    f"{r['speedup']:.2f}x speed-up",
                    f"near-linear: >= 0.8 x cores ({'met' if ok else 'NOT met'})",
                )
            )
    return out


def print_table(timing: list[dict], system: list[dict]) -> None:
    for line in timing_lines(timing) + system_lines(system):
        print(f"{line[0][:64]:64s} {line[1]:>28s}  {line[4]:>22s}  {line[5]}")


def machine() -> str:
    model = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    py = platform.python_version()
    return f"{model}, {os.cpu_count()} cores, Linux {platform.release()}, Python {py}"


def markdown(timing: list[dict], system: list[dict], command: str, notes: list[str]) -> str:
    head = "| what | ours | baseline | baseline's | ratio: median [min, max] | goal |\n" + (
        "|---|---|---|---|---|---|"
    )
    lines = [
        "# Benchmarks",
        "",
        f"Generated by `{command}` on {datetime.date.today().isoformat()}: {machine()}.",
        "",
        "Every figure is beside a baseline measured in the same run. Timing rows (C++, -O3,",
        "one thread): each of R repetitions times a batch of calls of ours and of the baseline",
        "in turn, alternating which goes first; the figures are the median per-call time with",
        "its min and max over the repetitions, and the ratio is the median (min, max) of the",
        "per-repetition ratios ours / baseline. Pinocchio runs in its own process, in turns",
        "alternating with ours: its ratio is that of the turns' medians. The Python baselines",
        "(numpy, scipy) are timed after ours: their ratio is that of the medians, with the",
        "extreme ratios of the two ranges. Absolute times are context only: this machine is",
        "shared and noisy.",
        "",
        "## Per call",
        "",
        head,
    ]
    for line in timing_lines(timing):
        lines.append("| " + " | ".join(line) + " |")
    lines += [
        "",
        "## System",
        "",
        "Latencies in microseconds as p50 / p99 / p99.9 / max.",
        "",
        "| what | ours | baseline | baseline's | ratio | goal |",
        "|---|---|---|---|---|---|",
    ]
    for line in system_lines(system):
        lines.append("| " + " | ".join(line) + " |")
    lines += ["", "How each system row was measured:", ""]
    for r in system:
        lines.append(f"- **{r['name']}**: {r.get('detail', '')}.")
    lines += ["", "## Notes", ""] + [f"- {n}" for n in notes] + [""]
    return "\n".join(lines)
