"""Table 4: the figure-8 drag, with the pen twisted about its shaft and across it, at three
intensities and R-T ratios 4, 2, 1, 0.5 (k_p 10, 5 rad/s): following indices and errors."""

from __future__ import annotations

from pathlib import Path

from .. import core
from .runner import describe, markdown_table, paper_scenario, run_cases, write_csv

PAPER = {  # (intensity, R-T ratio): (RFI, TFI, RTE [rad], TTE [mm])
    ("low", 4.0): (0.1296, 0.6148, 0.0093, 0.1046),
    ("low", 2.0): (0.8138, 0.8333, 0.0260, 0.1693),
    ("low", 1.0): (0.6554, 0.8647, 0.0575, 0.2633),
    ("low", 0.5): (0.8008, 0.9087, 0.0856, 0.3404),
    ("medium", 4.0): (0.1815, 0.7453, 0.0180, 0.1567),
    ("medium", 2.0): (0.7633, 0.9374, 0.0452, 0.1876),
    ("medium", 1.0): (0.6231, 0.8815, 0.0712, 0.2847),
    ("medium", 0.5): (0.7000, 0.9407, 0.1226, 0.3455),
    ("high", 4.0): (0.1692, 0.8519, 0.0291, 0.1140),
    ("high", 2.0): (0.8190, 0.9440, 0.0727, 0.1832),
    ("high", 1.0): (0.7173, 0.7725, 0.0812, 0.2728),
    ("high", 0.5): (0.6133, 0.8714, 0.1755, 0.3303),
}


def case(args):
    from ..metrics import summary

    intensity, kr, duration = args
    # The hand on the proxy directly: through the virtual Omni's passive gimbal little of the
    # twist would arrive (docs/experiments.md), and the paper's RFI needs it. Its shaft twist
    # turns the tool (c_r M = 0.5 rad/s at medium) as fast as the drag turns it over the sphere
    # (7.5 mm/s on 15 mm): a person twisting the pen as they drag it, not a token moment.
    s = paper_scenario(
        w=5.0,
        k_p=10.0,
        k_r=kr,
        wrench="figure8_twist",
        intensity=intensity,
        hand="script",
        moment=5.0,
        duration=duration,
    )
    m = summary(s.run(), settle=s.settle)
    return [intensity, kr, m["RFI"], m["TFI"], m["RTE"], m["TTE"] * 1e3]


def run(out: Path, short: bool = False, jobs: int | None = None) -> list:
    cases = [
        (i, k, 6.0 if short else 10.0)
        for i in core.WrenchProfile.INTENSITIES
        for k in (4.0, 2.0, 1.0, 0.5)
    ]
    rows = run_cases(case, cases, jobs, "table4")  # (intensity, ratio, RFI, TFI, RTE, TTE)
    header = ["intensity", "rt_ratio", "rfi", "tfi", "rte_rad", "tte_mm"]
    write_csv(out / "table4.csv", header, rows)
    fmt = []
    for r in rows:
        p = PAPER[(r[0], r[1])]
        fmt.append(
            [
                r[0],
                f"{r[1]:g}",
                f"{r[2]:.3f} ({p[0]:.3f})",
                f"{r[3]:.3f} ({p[1]:.3f})",
                f"{r[4]:.4f} ({p[2]:.4f})",
                f"{r[5]:.4f} ({p[3]:.4f})",
            ]
        )
    (out / "table4.md").write_text(
        "# Table 4: figure-8 operation with the DVF\n\n"
        + describe(__doc__)
        + "\nEach cell: ours (paper).\n\n"
        + markdown_table(["intensity", "R-T ratio", "RFI", "TFI", "RTE [rad]", "TTE [mm]"], fmt)
        + "\n\n"
        + discussion(rows)
        + "\n\n"
        "![table4](table4.png)\n"
    )
    from ..plot import pyplot, save_figure

    plt = pyplot()

    fig, ax = plt.subplots(figsize=(5, 3.5))
    for intensity in core.WrenchProfile.INTENSITIES:
        sel = [r for r in rows if r[0] == intensity]
        ax.plot([r[1] for r in sel], [r[2] for r in sel], "o-", label=f"RFI, {intensity}")
    ax.set_xscale("log", base=2)
    ax.set_xlabel("R-T ratio k_r")
    ax.set_ylabel("RFI")
    ax.legend(fontsize=8)
    save_figure(fig, out / "table4.png")
    return rows


def _span(values) -> str:
    values = list(values)
    lo, hi = min(values), max(values)
    return f"{lo:.2f}" if f"{lo:.2f}" == f"{hi:.2f}" else f"{lo:.2f}-{hi:.2f}"


def discussion(rows) -> str:
    """What the paper's Table 4 shows beside what these rows show, every figure from the rows
    or from PAPER."""
    ratios = sorted({r[1] for r in rows})
    top = max(ratios)

    def falls(pairs):  # (ratio, value) pairs: strictly lower at every step up of the ratio
        v = [x for _, x in sorted(pairs)]
        return all(b < a for a, b in zip(v, v[1:]))

    intensities = sorted({r[0] for r in rows})
    ours_falls = all(falls([(r[1], r[2]) for r in rows if r[0] == i]) for i in intensities)
    paper_falls = all(
        falls([(k[1], v[0]) for k, v in PAPER.items() if k[0] == i]) for i in intensities
    )
    rte_falls = all(falls([(r[1], r[4]) for r in rows if r[0] == i]) for i in intensities)
    paper_rte = all(
        falls([(k[1], v[2]) for k, v in PAPER.items() if k[0] == i]) for i in intensities
    )
    paper_top = _span(v[0] for k, v in PAPER.items() if k[1] == top)
    paper_rest = _span(v[0] for k, v in PAPER.items() if k[1] != top)
    ours_top = _span(r[2] for r in rows if r[1] == top)
    ours_rest = _span(r[2] for r in rows if r[1] != top)
    return (
        f"RTE falls as the R-T ratio grows at every intensity: {'yes' if rte_falls else 'no'} "
        f"(in the paper: {'yes' if paper_rte else 'no'}). Translation follows the drag (TFI "
        f"{_span(r[3] for r in rows)}; the paper's {_span(v[1] for v in PAPER.values())}). "
        f"The paper's RFI is lowest at ratio {top:g} ({paper_top}) and {paper_rest} at the "
        "lower ratios, in no steady order (falling at every step at every intensity: "
        f"{'yes' if paper_falls else 'no'}). Ours is {ours_top} at ratio {top:g} and "
        f"{ours_rest} below it, falling at every step at every intensity: "
        f"{'yes' if ours_falls else 'no'}. "
        + (
            "It falls because the larger k_r, the larger the share of the rotational command "
            "that the log-error feedback takes (turning the tool with the sphere's normal as "
            "it slides) against the admittance to the operator's shaft twist (c_r m_z), which "
            "the compliance passes alone (the twist across the shaft is filtered out). "
            if ours_falls
            else ""
        )
        + "It hardly moves with the intensity because the scripted hand scales "
        "its force and its moments together, and it does not drop at ratio "
        f"{top:g} as the paper's does, where a person's moments follow the motion in ways a "
        "script does not. The operator's across-shaft wobble is at a harmonic the drag does not "
        "have (3w): locked to the drag's phase it would decide RFI's sign by that phase alone."
    )
