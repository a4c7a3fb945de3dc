"""A 3D view of a run as an animated GIF: the tool (its tip and shaft), the reference on the
constraint with its normal, the tool's recent path and, for a sphere, the beating surface
itself. From a simulated run or a daemon's log (matplotlib, headless; Pillow writes the GIF)."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def frames_from_sim(run: dict, scenario) -> dict:
    """The arrays view() draws, from simulate's run of `scenario` (its sphere)."""
    t = run["t"]
    radius = scenario.r0 + scenario.dr * np.sin(scenario.w * t)
    center = np.tile(np.asarray(scenario.center, float), (len(t), 1))
    return frames_of(run, center, radius, [""] * len(t))


def frames_from_log(run: dict) -> dict:
    """The arrays view() draws, from a daemon log read by runlog.load_run: the proxy and the
    true reference of the logged environment each control cycle; the surface when it is a
    sphere (its centre and radius as the daemon extrapolated them: runlog's "surface")."""
    n = len(run["t"])
    center, radius = np.full((n, 3), np.nan), np.full(n, np.nan)
    for k, known in enumerate(run["surface"]):
        if known is not None and known[0] == "sphere":
            center[k], radius[k] = known[1][:3], known[1][3]
    from .codes import safety_names

    names = safety_names()
    return frames_of(run, center, radius, [names.get(s, "") for s in run["safety"]])


def frames_of(run: dict, center, radius, state) -> dict:
    """The arrays view() draws: the run's time, poses and errors (eq. 30), the sphere's
    centre and radius and the safety state's name at each of its rows."""
    keys = ("t", "X_WT", "X_WD", "e_p", "e_r")
    return {**{k: run[k] for k in keys}, "center": center, "radius": radius, "state": state}


def readout(frames: dict, k: int) -> str:
    """The frame's title: the time, e_p and e_r (eq. 30) in the units that show them, and the
    daemon's safety state where the run has one."""
    from .plot import angle_label, length_label

    e_p, e_r = frames["e_p"][k], frames["e_r"][k]
    errors = f"e_p {length_label(e_p)}, e_r {angle_label(e_r)}" if np.isfinite(e_p) else ""
    return "   ".join(x for x in (f"t = {frames['t'][k]:.2f} s", errors, frames["state"][k]) if x)


def view(
    frames: dict,
    path: Path,
    fps: float = 15.0,
    speed: float = 1.0,
    trail: float = 1.0,
    progress=None,
):
    """Writes the animation to `path` (GIF): `fps` frames per second of the GIF, `speed` x real
    time, the tool's path over the last `trail` seconds; `progress(done, total)` is called
    after each frame drawn. Returns the number of frames."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    from .plot import pyplot

    if not (fps > 0 and speed > 0 and trail >= 0):
        raise ValueError(
            f"view: fps {fps}, speed {speed}, trail {trail}: expected fps > 0, speed > 0, "
            "trail >= 0"
        )
    t = frames["t"]
    ok = np.isfinite(frames["X_WD"][:, 0, 0])
    if not ok.any():
        raise ValueError("view: no reference in the run (the environment never arrived)")
    shown = np.arange(t[ok][0], t[-1], speed / fps)
    index = np.searchsorted(t, shown)
    plt = pyplot()
    fig = plt.figure(figsize=(6, 5.5))
    ax = fig.add_subplot(projection="3d")
    mm = 1e3
    p, p_d = frames["X_WT"][:, :3, 3] * mm, frames["X_WD"][:, :3, 3] * mm
    span = np.nanmax(np.abs(np.r_[p, p_d[ok]]), axis=0).max() * 1.1
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 30), np.linspace(0, np.pi, 16))
    unit = np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)])
    shaft = 0.5 * span

    def draw(i):
        k = index[i]
        ax.cla()
        ax.set_xlim(-span, span)
        ax.set_ylim(-span, span)
        ax.set_zlim(-span, span)
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
        ax.set_zlabel("z [mm]")
        if np.isfinite(frames["radius"][k]):
            c, r = frames["center"][k] * mm, frames["radius"][k] * mm
            ax.plot_wireframe(*(c[:, None, None] + r * unit), color="0.8", lw=0.4)
        past = (t >= t[k] - trail) & (t <= t[k])
        ax.plot(*p[past].T, color="C0", lw=1.0)
        R = frames["X_WT"][k, :3, :3]
        ax.plot(*np.c_[p[k], p[k] + shaft * R[:, 2]], color="C0", lw=2.5, label="tool")
        if ok[k]:
            z_d = frames["X_WD"][k, :3, 2]
            ax.plot(*np.c_[p_d[k], p_d[k] + 0.6 * shaft * z_d], color="C1", lw=1.5)
            ax.scatter(*p_d[k], color="C1", s=12, label="reference")
        ax.set_title(readout(frames, k), fontsize=9)
        ax.legend(loc="upper left", fontsize=7)

    anim = FuncAnimation(fig, draw, frames=len(index))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    anim.save(str(path), writer=PillowWriter(fps=fps), progress_callback=progress)
    plt.close(fig)
    return len(index)
