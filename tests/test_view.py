"""dvf-rt view: the 3D animation of a simulated run; its frames follow the run's clock."""

import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from dvf_rt.config import Scenario
from dvf_rt.view import frames_from_sim, readout, view

DVF = [sys.executable, "-m", "dvf_rt.cli"]


def test_one_frame_per_fps_of_run_time_at_the_speed_asked(tmp_path):
    s = Scenario(duration=1.0, w=5.0)
    frames = frames_from_sim(s.run(), s)
    # the sphere drawn is the one simulated: r0 + dr sin(w t) at the frame's time
    np.testing.assert_allclose(frames["radius"][500], 0.015 + 0.005 * np.sin(5.0 * 0.5))
    calls = []
    n = view(frames, tmp_path / "v.gif", 10, 0.5, 0.2, progress=lambda *a: calls.append(a))
    assert n == 20  # 1 s of run at half speed, 10 frames per second of GIF
    assert calls == [(k, 20) for k in range(20)]
    # each frame says when it is and how far the tool is off, in the unit that shows it
    e_p, e_r = frames["e_p"][500], frames["e_r"][500]
    assert e_p < 1e-3 and e_r >= 1e-2  # um below 1 mm; rad from 10 mrad
    assert readout(frames, 500) == f"t = 0.50 s   e_p {e_p * 1e6:.3g} um, e_r {e_r:.3g} rad"
    with Image.open(tmp_path / "v.gif") as im:
        assert im.n_frames == 20


@pytest.mark.parametrize("args", [["--fps", "0"], ["--speed", "-1"], ["--trail", "-0.1"]])
def test_bad_arguments_exit_2_saying_what(args, tmp_path):
    done = subprocess.run(
        DVF + ["view", "--gif", str(tmp_path / "x.gif"), *args], capture_output=True, text=True
    )
    assert done.returncode == 2 and "expected fps > 0" in done.stderr
    assert not (tmp_path / "x.gif").exists()


@pytest.mark.parametrize(
    "args, said",
    [
        (["--live", "LOG"], "not both"),
        (["--rerun"], "--rerun shows a LOG"),
        (["--live", "--no-serve"], "--no-serve: nothing would be shown"),
        (["--live", "--web-port", "0"], "--web-port 0: expected a tcp port"),
        (["--live", "--grpc-port", "9090"], "both 9090"),
        (["--live", "--stop-after", "-1"], "--stop-after -1.0: expected a time > 0"),
        (["--live", "--rate", "0"], "--rate 0.0: expected a rate > 0"),
        (["LOG", "--rerun", "--save", "SAVED"], "exists; pass --overwrite"),
        (["missing.lcm", "--rerun"], "missing.lcm: no such file"),
        (["--save", "x.rrd"], "--save is rerun's: with --live or LOG --rerun"),
    ],
)
def test_the_viewer_s_options_are_refused_by_name_before_anything_starts(args, said, tmp_path):
    log, saved = tmp_path / "run.lcm", tmp_path / "saved.rrd"
    log.write_bytes(b"")
    saved.write_bytes(b"kept")
    args = [str(log) if a == "LOG" else str(saved) if a == "SAVED" else a for a in args]
    done = subprocess.run(DVF + ["view", *args], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 2 and said in done.stderr, done.stderr
    assert saved.read_bytes() == b"kept"


def test_an_internal_error_is_one_line_and_exit_70_and_its_traceback_is_shown_with_v(
    monkeypatch, capsys
):
    """A bug is not a user's mistake: one line naming it (no traceback) and its own exit code;
    -v, before or after the command, prints the traceback."""
    from dvf_rt import cli
    from dvf_rt.cli import info

    def broken(args):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(info, "run", broken)
    for argv, traceback in [(["info"], False), (["-v", "info"], True), (["info", "-v"], True)]:
        assert cli.main(argv) == 70
        err = capsys.readouterr().err
        assert ("Traceback" in err) == traceback, err
        assert "ZeroDivisionError" in err and "a bug" in err
        if not traceback:
            assert err.strip() == (
                "dvf-rt info: internal error: ZeroDivisionError: a bug (a bug in dvf-rt; -v "
                "shows its traceback)"
            )


@pytest.mark.parametrize(
    "command", ["arm", "status", "configure", "log", "replay", "calibrate", "up", "view"]
)
def test_a_command_with_exit_codes_of_its_own_lists_them_in_its_help(command):
    done = subprocess.run(DVF + [command, "--help"], capture_output=True, text=True)
    assert done.returncode == 0 and "Exit codes" in done.stdout.replace("\n", " ")
