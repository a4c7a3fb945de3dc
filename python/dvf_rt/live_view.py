"""A run in rerun's viewer: the daemon's messages (proxy_state_t, status_t, environment_t) as
entities on the run clock, whether they come live from the bus (`dvf-rt view --live`) or from
a log (`dvf-rt view LOG --rerun`): one RunView takes them either way.

Entities, in SI units (metres, seconds, radians, newtons), on the timeline "t" [s] (the
daemon's run clock, proxy_state_t.t) and "cycle" (its control cycle):
  world/surface         the constraint the cycle used, extrapolated to the cycle's time as the
                        daemon does (runlog.TickEnvironment): sphere and ellipsoid as
                        wireframes, plane as a square patch about the reference, circle as a
                        line
  world/tool            the tool's pose X_WT; world/tool/shaft its z axis
  world/tool/wrench     the hand's force f_T in the tool frame (eq. 29), FORCE_SCALE m per N
  world/reference       the reference's pose X_WD; world/reference/normal its z axis, the normal
  world/path            the tool's tip over the last `trail` seconds
  errors/e_p_um         e_p [um] (eq. 30)          errors/e_r_mrad  e_r [mrad] (eq. 30)
  hand/force_N          |f_T| [N]
  safety/state          the SAFETY_* code of each cycle; safety/log each transition and why
"""

from __future__ import annotations

import collections
import math

import numpy as np

from .channels import ENVIRONMENT_CHANNEL, PROXY_STATE_CHANNEL, STATUS_CHANNEL
from .codes import safety_names
from .runlog import TickEnvironment

CHANNELS = (PROXY_STATE_CHANNEL, STATUS_CHANNEL, ENVIRONMENT_CHANNEL)
# Colours (RGB), one per entity; the browser test looks for them in the viewer.
TOOL_COLOR = (230, 40, 200)
REFERENCE_COLOR = (255, 150, 0)
SURFACE_COLOR = (40, 150, 255)
WRENCH_COLOR = (40, 200, 80)
E_P_COLOR = (220, 30, 30)
E_R_COLOR = (120, 60, 220)
SHAFT = 0.02  # [m] length of the tool's shaft and of the normal drawn
LINE = 0.0004  # [m] radius of the lines drawn
FORCE_SCALE = 0.01  # [m/N] length of the force arrow per newton
PLANE_PATCH = 0.04  # [m] side of the plane's square drawn about the reference
TARGET_RADIUS = 0.004  # [m] radius of the ring drawn about the reference in its tangent plane
CIRCLE_POINTS = 96  # [-] points of a circle drawn
SERIES_WINDOW = 10.0  # [s] of run time the plots show, up to the time cursor
ENVIRONMENTS_KEPT = 256  # [-] newest environment states kept by seq (a cycle names its own)


def blueprint(live: bool):
    """The viewer's layout: the 3D scene beside e_p, e_r, the force and the safety state, the
    plots over the last SERIES_WINDOW seconds before the time cursor; `live`: the cursor
    follows the newest cycle (else it starts paused, for scrubbing a log)."""
    import rerun as rr
    import rerun.blueprint as rrb

    window = rr.VisibleTimeRange(
        "t",
        start=rr.TimeRangeBoundary.cursor_relative(seconds=-SERIES_WINDOW),
        end=rr.TimeRangeBoundary.cursor_relative(),
    )

    # the x axis drawn over the window queried: left to itself, the web viewer kept the span of
    # its first fit and the y range fitted then, clipping the newer data (seen in Chromium)
    def series(origin, name):
        return rrb.TimeSeriesView(
            origin=origin,
            name=name,
            time_ranges=window,
            axis_x=rrb.TimeAxis(view_range=window.range),
        )

    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="world", name="tool, reference and surface [m]"),
            rrb.Vertical(
                series("errors/e_p_um", "e_p [um]"),
                series("errors/e_r_mrad", "e_r [mrad]"),
                series("hand/force_N", "|f| hand [N]"),
                series("safety/state", "safety state"),
                rrb.TextLogView(origin="safety/log", name="safety transitions"),
            ),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(
            timeline="t", play_state="following" if live else "paused", state="collapsed"
        ),
        collapse_panels=True,
    )


class RunView:
    """Logs one daemon run's messages to `recording` (a rerun.RecordingStream). `run_id`: the
    run to show; None takes the first daemon run heard. The 3D scene is drawn at the first cycle
    of each 1/`rate` s of run time (the series take every cycle); the path covers the last
    `trail` seconds."""

    def __init__(self, recording, run_id: int | None = None, trail: float = 1.0, rate=50.0):
        import rerun as rr

        if not (math.isfinite(trail) and trail >= 0 and math.isfinite(rate) and rate > 0):
            raise ValueError(
                f"RunView: trail {trail}, rate {rate}: expected trail >= 0 [s] and rate > 0 [Hz]"
            )
        self.rr, self.rec = rr, recording
        self.run_id, self.trail, self.rate = run_id, trail, rate
        self.safety_name = safety_names()
        self.environments: collections.OrderedDict = collections.OrderedDict()
        self.environment = TickEnvironment(self.environments)
        self.path: collections.deque = collections.deque()
        self.drawn_slot = -math.inf  # the 1/rate slot of run time last drawn
        self.t = None  # [s] the newest cycle's run time
        self.cycle_safety, self.changed_at = None, None  # the cycles' state, since [s]
        self.safety = None  # (state, reason) last written to safety/log
        self.pending = None  # (state, reason) heard in a status, not yet written
        self.shown = collections.Counter()  # messages shown, by channel
        a = np.linspace(0, 2 * np.pi, CIRCLE_POINTS + 1)
        ring = TARGET_RADIUS * np.column_stack([np.cos(a), np.sin(a), np.zeros_like(a)])
        self.target = rr.LineStrips3D([ring], radii=LINE, colors=[REFERENCE_COLOR])
        rec = recording
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        rec.log("errors/e_p_um", rr.SeriesLines(colors=[E_P_COLOR], names=["e_p"]), static=True)
        rec.log("errors/e_r_mrad", rr.SeriesLines(colors=[E_R_COLOR], names=["e_r"]), static=True)
        rec.log("hand/force_N", rr.SeriesLines(colors=[WRENCH_COLOR], names=["|f|"]), static=True)
        codes = " ".join(f"{code} {name}" for code, name in sorted(self.safety_name.items()))
        rec.log("safety/state", rr.SeriesLines(names=[codes]), static=True)

    def message(self, channel: str, m) -> None:
        """One decoded message off `channel` (the default channel names)."""
        if channel == ENVIRONMENT_CHANNEL:
            self.environments[m.seq] = m
            while len(self.environments) > ENVIRONMENTS_KEPT:
                self.environments.popitem(last=False)
        elif channel == STATUS_CHANNEL and m.component == "dvf-rtd" and self.mine(m.run_id):
            self.status(m)
        elif channel == PROXY_STATE_CHANNEL and self.mine(m.run_id):
            self.proxy_state(m)
        else:
            return
        self.shown[channel] += 1

    def mine(self, run_id: int) -> bool:
        if self.run_id is None and run_id != 0:
            self.run_id = run_id
        return run_id == self.run_id

    def status(self, m) -> None:
        heard = (self.safety_name.get(m.safety, str(m.safety)), m.reason)
        self.pending = heard if heard != self.safety else None
        self.write_safety()

    def write_safety(self) -> None:
        """A transition heard in a status (a new state, or a new reason for it) into
        safety/log once the cycles are in that state: at the first cycle in it, or for a new
        reason alone at the newest cycle (status_t is stamped by the wall clock, the cycles by
        the run clock)."""
        if self.pending is None or self.cycle_safety is None:
            return
        state, reason = self.pending
        if state != self.safety_name.get(self.cycle_safety):
            return
        new_state = self.safety is None or state != self.safety[0]
        self.rec.set_time("t", duration=self.changed_at if new_state else self.t)
        level = "INFO" if state == "ARMED" else "WARN"
        self.rec.log("safety/log", self.rr.TextLog(f"{state}: {reason}", level=level))
        self.safety, self.pending = self.pending, None

    def proxy_state(self, m) -> None:
        known = self.environment.start(m)  # the state of the cycle's first tick
        self.cycle(m, known)
        self.environment.finish(m)

    def cycle(self, m, known: bool) -> None:
        rr, rec = self.rr, self.rec
        self.t = m.t
        if m.safety != self.cycle_safety:
            self.cycle_safety, self.changed_at = m.safety, m.t
            self.write_safety()
        rec.set_time("t", duration=m.t)
        rec.set_time("cycle", sequence=m.seq)
        f = np.asarray(m.F_T[3:], float)
        rec.log("errors/e_p_um", rr.Scalars(m.e_p * 1e6))
        rec.log("errors/e_r_mrad", rr.Scalars(m.e_r * 1e3))
        rec.log("hand/force_N", rr.Scalars(float(np.linalg.norm(f))))
        rec.log("safety/state", rr.Scalars(float(m.safety)))
        p = np.asarray(m.p_WT, float)
        self.path.append((m.t, p))
        while self.path and self.path[0][0] < m.t - self.trail:
            self.path.popleft()
        slot = math.floor(m.t * self.rate + 1e-6)  # the first cycle of each slot is drawn
        if slot <= self.drawn_slot:
            return
        self.drawn_slot = slot
        rec.log("world/tool", rr.Transform3D(translation=p, quaternion=xyzw(m.quat_WT)))
        rec.log("world/tool/shaft", arrow([0, 0, SHAFT], TOOL_COLOR))
        rec.log("world/tool/wrench", arrow(FORCE_SCALE * f, WRENCH_COLOR))
        rec.log(
            "world/path",
            rr.LineStrips3D([[q for _, q in self.path]], radii=LINE / 2, colors=[TOOL_COLOR]),
        )
        p_d = np.asarray(m.p_WD, float)
        if np.isfinite(p_d).all():
            rec.log("world/reference", rr.Transform3D(translation=p_d, quaternion=xyzw(m.quat_WD)))
            rec.log("world/reference/normal", arrow([0, 0, 0.6 * SHAFT], REFERENCE_COLOR))
            # a tool on its reference covers the normal (the same axis): the ring stays seen
            rec.log("world/reference/target", self.target)
        if known:
            kind = self.environment.kind
            rec.log("world/surface", surface(kind, self.environment.measured.params(m.t), p_d))


def xyzw(quat_wxyz):
    """rerun's quaternion (x, y, z, w) of a message's (w, x, y, z)."""
    import rerun as rr

    w, x, y, z = quat_wxyz
    return rr.Quaternion(xyzw=[x, y, z, w])


def arrow(vector, color):
    import rerun as rr

    return rr.Arrows3D(origins=[[0, 0, 0]], vectors=[vector], radii=LINE, colors=[color])


def surface(kind: str, params, about):
    """The archetype that draws an environment of `kind` with `params` (environment_t's
    layout); a plane's patch is centred on `about` (the reference) where it is finite."""
    import rerun as rr

    params = np.asarray(params, float)
    style = {"colors": [SURFACE_COLOR]}
    if kind == "sphere":
        r = max(params[3], 0.0)
        return rr.Ellipsoids3D(
            centers=[params[:3]],
            half_sizes=[[r, r, r]],
            fill_mode="MajorWireframe",
            line_radii=LINE / 2,
            **style,
        )
    if kind == "ellipsoid":
        return rr.Ellipsoids3D(
            centers=[params[:3]],
            half_sizes=[np.maximum(params[3:6], 0)],
            quaternions=[xyzw(params[6:10] / np.linalg.norm(params[6:10]))],
            fill_mode="MajorWireframe",
            line_radii=LINE / 2,
            **style,
        )
    if kind == "plane":
        n = params[3:6] / np.linalg.norm(params[3:6])
        c = about - np.dot(about - params[:3], n) * n if np.isfinite(about).all() else params[:3]
        u, v = in_plane(n)
        s = np.linspace(-0.5, 0.5, 5) * PLANE_PATCH
        strips = [[c + a * u + s[0] * v, c + a * u + s[-1] * v] for a in s]
        strips += [[c + s[0] * u + b * v, c + s[-1] * u + b * v] for b in s]
        return rr.LineStrips3D(strips, radii=LINE / 2, **style)
    n = params[3:6] / np.linalg.norm(params[3:6])  # circle
    u, v = in_plane(n)
    a = np.linspace(0, 2 * np.pi, CIRCLE_POINTS + 1)
    ring = params[:3] + params[6] * (np.outer(np.cos(a), u) + np.outer(np.sin(a), v))
    return rr.LineStrips3D([ring], radii=LINE / 2, **style)


def in_plane(n):
    """Two unit vectors completing the unit normal n to a right-handed frame."""
    u = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    return u, np.cross(n, u)


def show_log(view: RunView, path) -> None:
    """Every message of a daemon log, in the order logged."""
    from .runlog import read_events

    for channel, m in read_events(path, CHANNELS):
        view.message(channel, m)


def subscribe(lc, view: RunView) -> None:
    """Feeds `view` from the bus: each message as it comes (bytes that do not decode, or a
    message whose signature a SecureLCM refused, are not shown)."""
    import struct

    from .lcm_io import subscribe as subscribe_queued
    from .runlog import message_types

    types = message_types()

    def handler(channel, data):
        try:
            m = types[channel].decode(data)
        except (ValueError, OSError, struct.error, IndexError, OverflowError, MemoryError):
            return
        view.message(channel, m)

    for channel in CHANNELS:
        subscribe_queued(lc, channel, handler)
