"""The paper's experiments on the in-process simulator (accuracy also through dvf-rt up), the
fixture on a simulated arm (robot) and the heart as it is seen (tracking; neither in the
paper): each
writes DIR/NAME.csv, DIR/NAME.md (our numbers beside the paper's, and why they differ) and
DIR/NAME.png."""

from __future__ import annotations

from . import (
    accuracy,
    delay,
    fig4,
    fig5,
    fig6,
    fig7,
    robot,
    table2,
    table3,
    table4,
    table5,
    tracking,
)

EXPERIMENTS = {
    "table2": table2,
    "fig4": fig4,
    "fig5": fig5,
    "table3": table3,
    "table4": table4,
    "table5": table5,
    "fig6": fig6,
    "fig7": fig7,
    "delay": delay,
    "accuracy": accuracy,
    "robot": robot,
    "tracking": tracking,
}
