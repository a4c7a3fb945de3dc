"""dvf-rt view --live and LOG --rerun: a daemon run's messages as rerun entities on the run
clock, read back from the recording and checked against the log as LCM's own EventLog and the
generated decoders read it; and the live view of a running daemon in a real browser (Debian's
headless Chromium), its screenshot checked for what it shows, not pixel by pixel."""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import URL, logged_environment_at, run_keys_folder, start_up
from PIL import Image

from dvf_rt.channels import ENVIRONMENT_CHANNEL, PROXY_STATE_CHANNEL
from dvf_rt.codes import ARMED
from dvf_rt.live_view import (
    E_P_COLOR,
    E_R_COLOR,
    REFERENCE_COLOR,
    SURFACE_COLOR,
    TOOL_COLOR,
)

DVF = [sys.executable, "-m", "dvf_rt.cli"]
SCREENSHOT = Path(__file__).with_name("browser_screenshot.py")
SHOT_FIRST, SHOT_EVERY, SHOTS = 12, 4, 6  # [s], [s], [-]: the last at 32 s


@pytest.fixture(scope="module")
def daemon_log(module_netns, tmp_path_factory):
    log = tmp_path_factory.mktemp("live") / "run.lcm"
    cmd = DVF + ["up", "--duration", "3", "--log", str(log), "--lcm-url", URL, "-q"]
    subprocess.run(module_netns + cmd, check=True, capture_output=True, timeout=120)
    return log


def logged(path: Path, channel: str, cls) -> list:
    """The oracle: every message of `channel` in the log, as lcm.EventLog reads it."""
    import lcm

    return [cls.decode(e.data) for e in lcm.EventLog(str(path), "r") if e.channel == channel]


def recorded(rrd: Path) -> dict[str, list[dict]]:
    """The rows of a rerun recording, by entity: each row's timelines ("t" in seconds) and
    components (the value of a component logged once), in the order logged."""
    from rerun.chunk import RrdReader

    rows: dict[str, list[dict]] = {}
    for chunk in RrdReader(str(rrd)).store().stream():
        if chunk.is_static:
            continue
        batch = chunk.to_record_batch()
        columns = {n: batch.column(n).to_pylist() for n in batch.schema.names}
        for i in range(batch.num_rows):
            row = {n: one(v[i]) for n, v in columns.items() if n != "rerun.controls.RowId"}
            row["t"] = row["t"].value * 1e-9  # rerun keeps a duration in whole ns
            rows.setdefault(chunk.entity_path, []).append(row)
    return rows


def one(cell):
    """A component's value in a row: its one instance, or the list of them."""
    return cell[0] if isinstance(cell, list) and len(cell) == 1 else cell


def test_a_log_becomes_the_run_s_entities_on_its_own_clock(daemon_log, tmp_path):
    from dvf_rt.lcmtypes import environment_t, proxy_state_t

    rrd = tmp_path / "run.rrd"
    cmd = DVF + ["view", str(daemon_log), "--rerun", "--save", str(rrd), "--no-serve"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    proxies = logged(daemon_log, PROXY_STATE_CHANNEL, proxy_state_t)
    assert done.returncode == 0, done.stderr
    assert f"{len(proxies)} cycles shown" in done.stdout
    rows = recorded(rrd)

    # every cycle's errors, force and safety state, at the cycle's own time and number
    for entity, value in [
        ("/errors/e_p_um", lambda m: m.e_p * 1e6),
        ("/errors/e_r_mrad", lambda m: m.e_r * 1e3),
        ("/hand/force_N", lambda m: np.linalg.norm(m.F_T[3:])),
        ("/safety/state", lambda m: m.safety),
    ]:
        got = {r["cycle"]: (r["t"], r["Scalars:scalars"]) for r in rows[entity]}
        assert sorted(got) == [m.seq for m in proxies], entity
        for m in proxies:
            np.testing.assert_allclose(got[m.seq], (m.t, value(m)), rtol=1e-12, atol=1e-9)

    # the 3D scene at the rate asked (50 per second of run time), the tool and the reference
    # where the daemon put them
    by_seq = {m.seq: m for m in proxies}
    tool = rows["/world/tool"]
    slots = [int(np.floor(m.t * 50 + 1e-6)) for m in proxies]
    firsts = [m.seq for k, m in enumerate(proxies) if k == 0 or slots[k] > slots[k - 1]]
    assert [r["cycle"] for r in tool] == firsts
    assert len(firsts) == pytest.approx(proxies[-1].t * 50, abs=2)
    for r in tool:
        m = by_seq[r["cycle"]]
        np.testing.assert_allclose(r["Transform3D:translation"], m.p_WT, atol=1e-8)  # float32
        w, x, y, z = m.quat_WT
        np.testing.assert_allclose(r["Transform3D:quaternion"], [x, y, z, w], atol=1e-7)
    for r in rows["/world/reference"]:
        np.testing.assert_allclose(r["Transform3D:translation"], by_seq[r["cycle"]].p_WD, atol=1e-8)
    # the ring about each reference drawn: in its tangent plane, of the radius documented
    targets = rows["/world/reference/target"]
    assert [r["cycle"] for r in targets] == [r["cycle"] for r in rows["/world/reference"]]
    for r in targets:
        ring = np.asarray(r["LineStrips3D:strips"], float).reshape(-1, 3)
        np.testing.assert_allclose(np.linalg.norm(ring[:, :2], axis=1), 0.004, rtol=1e-6)
        assert np.all(ring[:, 2] == 0) and len(ring) > 32

    # the beating sphere each drawn cycle used, at that cycle's time: the state it names,
    # extrapolated here as docs/math.md says (the third derivative from the state before)
    envs = {}
    for e in logged(daemon_log, ENVIRONMENT_CHANNEL, environment_t):
        envs.setdefault(e.seq, e)
    run = {"proxy_states": proxies, "environments": envs}
    surface = rows["/world/surface"]
    assert [r["cycle"] for r in surface] == [k for k in firsts if by_seq[k].env_seq[0] >= 0]
    for r in surface:
        p = logged_environment_at(run, by_seq[r["cycle"]])
        np.testing.assert_allclose(r["Ellipsoids3D:centers"], p[:3], atol=1e-7)
        np.testing.assert_allclose(r["Ellipsoids3D:half_sizes"], [p[3]] * 3, rtol=1e-6)

    # the arm, said at the first cycle ARMED
    (armed,) = [r for r in rows["/safety/log"] if r["TextLog:text"].startswith("ARMED")]
    assert armed["t"] == pytest.approx(min(m.t for m in proxies if m.safety == ARMED), abs=1e-9)


def pixels_of(region: np.ndarray, color) -> int:
    """Pixels of a screenshot's region within 30 of `color` in every channel."""
    return int(np.all(np.abs(region.astype(int) - color) <= 30, axis=-1).sum())


def not_shown(png: Path) -> list[str]:
    """What a screenshot of the live view fails to show of the run: the tool, the reference and
    the sphere in the 3D view (the left three fifths), e_p and e_r drawn in their plots (right
    of the plots' legends); a viewer without the data shows none of them."""
    image = np.asarray(Image.open(png).convert("RGB"))
    height, width, _ = image.shape
    scene, plots = image[60 : height - 60, : width * 55 // 100], image[60:, width * 68 // 100 :]
    wanted = [
        ("tool", scene, TOOL_COLOR, 200),
        ("reference", scene, REFERENCE_COLOR, 100),
        ("surface", scene, SURFACE_COLOR, 500),
        ("e_p", plots, E_P_COLOR, 100),
        ("e_r", plots, E_R_COLOR, 100),
    ]
    return [
        f"{name}: {n} pixels, expected > {least}"
        for name, region, color, least in wanted
        if (n := pixels_of(region, color)) <= least
    ]


def test_the_live_view_shows_the_running_daemon_in_a_browser(netns, tmp_path):
    from dvf_rt.lcmtypes import proxy_state_t
    from dvf_rt.security import keygen

    log, rrd, shots = tmp_path / "run.lcm", tmp_path / "live.rrd", tmp_path
    up = start_up(netns, log, 30, "-q")
    keys = run_keys_folder(log)
    live = DVF + ["view", "--live", "--lcm-url", URL]
    view = subprocess.Popen(
        netns + live + ["--save", str(rrd), "--daemon-key-file", f"{keys}/daemon.key"],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    # a view that holds another deployment's daemon key shows nothing of this run
    foreign = keygen(tmp_path / "foreign.key")
    browser, browser_err = None, open(tmp_path / "browser.err", "w")
    stranger = subprocess.Popen(
        netns
        + live
        + [
            "--save",
            str(tmp_path / "foreign.rrd"),
            "--no-serve",
            "--stop-after",
            "3",
            "--daemon-key-file",
            str(foreign),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    try:
        lines = []
        for line in view.stdout:
            lines.append(line)
            if "ready" in line:
                break
        url = re.search(r"the viewer is at (\S+)", "".join(lines)).group(1)
        assert url.startswith("http://127.0.0.1:9090/")
        # the software rasterizer renders slowly and the viewer ingests behind it (seen 10-17 s
        # behind the daemon here, and further under load): a shot every few seconds, the first
        # that shows the run ends the wait
        browser = subprocess.Popen(
            netns
            + [sys.executable, str(SCREENSHOT), url + "&renderer=webgl", str(shots)]
            + [str(SHOT_FIRST), str(SHOT_EVERY), str(SHOTS)],
            stderr=browser_err,
        )
        missing = judged = None
        for k in range(SHOTS):
            png = shots / f"shot-{k}.png"
            while not png.exists() and browser.poll() is None:
                time.sleep(0.2)
            assert png.exists(), (tmp_path / "browser.err").read_text()
            judged, missing = png, not_shown(png)
            if not missing:
                break
        browser.kill()
        browser.wait()
        print(f"{judged.name} of {SHOTS} (every {SHOT_EVERY} s from {SHOT_FIRST} s) judged")
        view.send_signal(signal.SIGINT)
        out = "".join(lines) + view.communicate(timeout=30)[0]
        assert view.returncode == 0, out
        said = stranger.communicate(timeout=30)[0]
        assert stranger.returncode == 1 and "0 cycles shown" in said, said
        up.send_signal(signal.SIGINT)  # its logger writes the whole log
        up.communicate(timeout=60)
    finally:
        for p in (browser, view, stranger, up):
            if p is not None and p.poll() is None:
                p.kill()
                p.wait()
        browser_err.close()

    assert not missing, f"{judged}: {missing}"

    # what it showed was this daemon's run, cycle for cycle as its log holds them
    shown = re.search(r"run (\d+): (\d+) cycles shown", out)
    assert shown, out
    run_id, cycles = int(shown.group(1)), int(shown.group(2))
    daemon = {m.seq: m for m in logged(log, PROXY_STATE_CHANNEL, proxy_state_t)}
    assert {m.run_id for m in daemon.values()} == {run_id}
    e_p = recorded(rrd)["/errors/e_p_um"]
    assert len(e_p) == cycles > 1000  # 200 cycles a second for 12 s and more
    for r in e_p:
        np.testing.assert_allclose(r["Scalars:scalars"], daemon[r["cycle"]].e_p * 1e6)
