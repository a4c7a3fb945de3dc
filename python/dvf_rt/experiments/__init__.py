"""The paper's experiments on the in-process simulator: each writes DIR/NAME.csv, DIR/NAME.md
(our numbers beside the paper's, and why they differ) and DIR/NAME.png."""

from __future__ import annotations

from . import delay, fig5, table3

EXPERIMENTS = {"fig5": fig5, "table3": table3, "delay": delay}
