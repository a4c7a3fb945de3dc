"""docs/tutorial.md, run as written: its sh blocks in order in an empty folder (in a network
namespace of its own, over real udpm), then its Python block."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

TUTORIAL = Path(__file__).parents[1] / "docs" / "tutorial.md"


def blocks(language: str) -> list[str]:
    return re.findall(rf"^```{language}\n(.*?)^```", TUTORIAL.read_text(), re.M | re.S)


def test_the_tutorial_runs_as_written_and_shows_what_it_says(netns, tmp_path):
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}:{os.environ['PATH']}")
    said = []
    for block in blocks("sh"):
        done = subprocess.run(
            netns + ["bash", "-e", "-c", block],
            cwd=tmp_path,
            env=env,
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert done.returncode == 0, block + done.stdout + done.stderr
        assert "Traceback" not in done.stderr, done.stderr
        said.append(done.stdout)
    (python,) = blocks("python")
    done = subprocess.run(
        [sys.executable, "-c", python], cwd=tmp_path, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stdout + done.stderr
    out = "\n".join(said)
    # what the text says each step shows
    assert "TTE" in said[0] and (tmp_path / "sim.png").is_file()
    assert out.count("summary: run ") >= 3
    assert re.search(r"dvf-rtd run \d+: ARMED", said[2]), said[2]  # status --once, live
    assert "  intact" in said[3] and "reproduced bit for bit" in said[3], said[3]
    assert (tmp_path / "runs" / "kp10-report.png").is_file()
    assert said[4].startswith(f"runs{os.sep}kp10_export{os.sep}"), said[4]
    assert "t [s]" in said[4] and "e_p [m]" in said[4]
    tte = dict(re.findall(r"^(kp\d+): TTE ([0-9.]+) mm", done.stdout, re.M))
    assert float(tte["kp2"]) > float(tte["kp10"]), done.stdout  # "the softer gain ..."
    assert (tmp_path / "runs" / "compare.png").is_file()
