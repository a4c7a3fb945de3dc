"""The built-in default scenario: the paper's beating-heart sphere experiment."""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

from . import core


def rpy_of(R) -> list[float]:
    """Roll, pitch, yaw of R = Rz(yaw) Ry(pitch) Rx(roll): dvf-rtd's proxy.rpy for a pose."""
    return [
        float(np.arctan2(R[2, 1], R[2, 2])),
        float(-np.arcsin(np.clip(R[2, 0], -1.0, 1.0))),
        float(np.arctan2(R[1, 0], R[0, 0])),
    ]


# The controller's, the cycle's and the hand's defaults are the C++ core's (ControllerConfig{},
# CycleConfig{}, WrenchProfileConfig{}): one source of truth.
_CONTROLLER = core.ControllerConfig()
_CYCLE = core.RtCycle.DEFAULTS
_HAND = core.WrenchProfile.DEFAULTS
_SERVO = core.ArmServo.DEFAULTS
ROBOTS = ("none", "panda")
# The forecast's model of the servo: none (a perfect servo), delay (its delay only), full (its
# delay, and its inverse on the feed-forward: bandwidth and filter).
SERVO_FORECASTS = ("none", "delay", "full")
# [N m] the medium moment through the Omni: its passive gimbal transmits little before it turns
# into its stops (the core's default is for a hand on the proxy directly)
DEVICE_MOMENT = 0.002
# The Omni's joints at the start: a well-conditioned pose in the middle of its workspace.
DEVICE_START = np.array([0.0, 0.7, -1.0, 0.0, 0.5, 0.0])


def _p(default, unit, doc):
    """A scenario parameter: its default, its unit and what it is (for --help and info)."""
    return field(default=default, metadata={"unit": unit, "doc": doc})


@dataclass
class Scenario:
    """Beating-heart sphere r = r0 + dr sin(w t); the operator drags along x (inertial)."""

    r0: float = _p(0.015, "m", "mean sphere radius")
    dr: float = _p(0.005, "m", "radius amplitude")
    w: float = _p(5.0, "rad/s", "deforming frequency")
    center: tuple = _p(
        (0.0, 0.0, 0.0),
        "m",
        "sphere centre (with a robot: from where the sphere is placed so that the tool starts "
        "as without one, 2 mm above the surface along `start`)",
    )
    k_p: float = _p(_CONTROLLER.k_p, "1/s", "log-feedback gain")
    k_r: float = _p(_CONTROLLER.k_r, "-", "rotation-translation (R-T) ratio")
    c_r: float = _p(_CONTROLLER.c_r, "rad/(s N m)", "rotational admittance gain")
    c_p: float = _p(_CONTROLLER.c_p, "m/(s N)", "translational admittance gain (100 mm/s per N)")
    feedforward: str = _p(_CONTROLLER.feedforward, "", "none | dc | dft")
    law: str = _p(_CONTROLLER.law, "", "separate | double_geodesic | logarithmic")
    v_max: float = _p(_CONTROLLER.v_max, "m/s", "proxy speed limit (0: none)")
    w_max: float = _p(_CONTROLLER.w_max, "rad/s", "proxy angular speed limit (0: none)")
    a_max: float = _p(_CONTROLLER.a_max, "m/s^2", "proxy acceleration limit (0: none)")
    alpha_max: float = _p(_CONTROLLER.alpha_max, "rad/s^2", "angular acceleration limit (0: none)")
    blend_time: float = _p(_CONTROLLER.blend_time, "s", "bumpless transfer after a change")
    duration: float = _p(10.0, "s", "length of the run")
    haptic_rate: float = _p(_CYCLE["haptic_rate"], "Hz", "proxy, hand and device rate")
    control_rate: float = _p(_CYCLE["control_rate"], "Hz", "DVF controller rate")
    environment_rate: float = _p(
        0.0,
        "Hz",
        "environment states per second, extrapolated between (as the daemon does); 0: the "
        "simulator has the analytic surface, the daemon's environment peer its default 500",
    )
    transport_delay: float = _p(_CYCLE["transport_delay"], "s", "command to proxy")
    wrench: str = _p(_HAND["kind"], "", " | ".join(core.WrenchProfile.KINDS))
    intensity: str = _p(
        _HAND["intensity"], "", " | ".join(core.WrenchProfile.INTENSITIES) + " (x 0.5, 1, 2)"
    )
    axis: tuple = _p(_HAND["axis"], "-", "force direction or pivot axis (world)")
    frequency: float = _p(_HAND["frequency"], "Hz", "of the hand's motion")
    force: float = _p(_HAND["force"], "N", "medium force amplitude")
    moment: float = _p(
        -1.0,
        "N m",
        f"medium moment amplitude; < 0: {_HAND['moment']:g} on the proxy directly, "
        f"{DEVICE_MOMENT:g} through the device (its passive gimbal transmits little before it "
        "turns into its stops)",
    )
    seed: int = _p(0, "-", "random seed (noise hand, device noise)")
    hand: str = _p("device", "", "device: through the virtual Omni and eq. 29 | script")
    estimator: str = _p(
        "observer",
        "",
        "with the device: observer (momentum observer, 14-27 ms) | sg (eq. 29, 100 ms delay; "
        "the paper's experiments)",
    )
    settle: float = _p(1.0, "s", "left out of the metrics (the initial approach)")
    start: tuple = _p((0.3, 0.0, 1.0), "-", "direction of the start from the centre")
    robot: str = _p(
        "none",
        "",
        "none: the paper's virtual proxy | panda: the fixture on a simulated Panda's measured "
        "tool, its joints commanded in lockstep (docs/robot.md)",
    )
    servo_bandwidth: float = _p(_SERVO["bandwidth"], "Hz", "with a robot: its joint servo's")
    servo_delay: float = _p(_SERVO["delay"], "s", "with a robot: command to its servo")
    servo_forecast: str = _p(
        "full",
        "",
        "with a robot and dft: the forecast's model of its servo, of its own figures "
        "(docs/robot.md): " + " | ".join(SERVO_FORECASTS),
    )

    @property
    def moment_amplitude(self) -> float:
        """The medium moment amplitude in effect [N m]."""
        if self.moment >= 0:
            return self.moment
        return DEVICE_MOMENT if self.hand == "device" else _HAND["moment"]

    def sphere(self) -> core.Sphere:
        return core.Sphere(self.sphere_center(), self.r0, self.dr, self.w)

    def arm(self):
        """(arm model, start joints), or None without a robot. ValueError for an unknown one."""
        if self.robot not in ROBOTS:
            raise ValueError(f"Scenario: robot '{self.robot}' is not one of {', '.join(ROBOTS)}")
        if self.robot == "none":
            return None
        from . import arm

        return arm.load_panda(arm.INSTRUMENT_X_ET), arm.panda_ready()

    def servo_model(self) -> core.ServoModel:
        """The forecast's model of the servo (servo_forecast of the servo's own figures).
        ValueError for an unknown kind."""
        if self.servo_forecast not in SERVO_FORECASTS:
            raise ValueError(
                f"Scenario: servo_forecast '{self.servo_forecast}' is not one of "
                f"{', '.join(SERVO_FORECASTS)}"
            )
        if self.servo_forecast == "none":
            return core.ServoModel()
        if self.servo_forecast == "delay":
            return core.ServoModel(delay=self.servo_delay)
        return core.ServoModel(bandwidth=self.servo_bandwidth, delay=self.servo_delay)

    def sphere_center(self) -> np.ndarray:
        """The centre [m]: `center`, or with a robot `center` plus where the arm's tool starts
        less (r0 + 2 mm) along `start`."""
        center = np.asarray(self.center, float)
        arm = self.arm()
        if arm is None:
            return center
        n = np.asarray(self.start, float)
        return center + arm[0].tool_pose(arm[1])[:3, 3] - (self.r0 + 0.002) * n / np.linalg.norm(n)

    def controller(self) -> core.ControllerConfig:
        return core.ControllerConfig(
            k_p=self.k_p,
            k_r=self.k_r,
            c_r=self.c_r,
            c_p=self.c_p,
            feedforward=self.feedforward,
            law=self.law,
            v_max=self.v_max,
            w_max=self.w_max,
            a_max=self.a_max,
            alpha_max=self.alpha_max,
            blend_time=self.blend_time,
        )

    def profile(self) -> core.WrenchProfile:
        return core.WrenchProfile(
            self.wrench,
            self.intensity,
            np.asarray(self.axis, float),
            self.frequency,
            force=self.force,
            moment=self.moment_amplitude,
            seed=self.seed,
        )

    def initial_pose(self) -> np.ndarray:
        """2 mm above the surface along `start`, the shaft tilted 0.07 rad off the normal
        (the 'inkwell' start: the controller first pulls the tool onto the reference)."""
        n = np.asarray(self.start, float)
        n /= np.linalg.norm(n)
        x = np.cross([0.0, 1.0, 0.0], n)
        x = x / np.linalg.norm(x) if np.linalg.norm(x) > 1e-9 else np.array([1.0, 0, 0])
        R = np.column_stack([x, np.cross(n, x), n]) @ core.so3_exp([0.05, 0.05, 0.0])
        g = np.eye(4)
        g[:3, :3] = R
        g[:3, 3] = self.sphere_center() + (self.r0 + 0.002) * n
        return g

    def run(self) -> dict:
        if self.hand not in ("device", "script"):
            raise ValueError(f"Scenario: hand '{self.hand}' is not one of device, script")
        device = {}
        if self.hand == "device":
            from .device import load_model

            device = dict(
                device=load_model(),
                device_q0=DEVICE_START,
                seed=self.seed,
                estimator=self.estimator,
            )
        arm = self.arm()
        if arm is not None:
            robot = dict(
                arm=arm[0],
                arm_q0=arm[1],
                servo=core.ArmServo(
                    rate=self.haptic_rate, bandwidth=self.servo_bandwidth, delay=self.servo_delay
                ),
                servo_model=self.servo_model(),
            )
        else:
            robot = {}
        return core.simulate(
            self.sphere(),
            duration=self.duration,
            haptic_rate=self.haptic_rate,
            control_rate=self.control_rate,
            transport_delay=self.transport_delay,
            environment_rate=self.environment_rate,
            g0=self.initial_pose(),
            controller=self.controller(),
            wrench=self.profile(),
            **device,
            **robot,
        )

    def describe(self) -> list[tuple[str, object, str]]:
        """(name, value, unit) of every parameter, the moment as it takes effect."""
        rows = []
        for f in fields(self):
            value = self.moment_amplitude if f.name == "moment" else getattr(self, f.name)
            rows.append((f.name, value, f.metadata["unit"]))
        return rows


DEFAULT_SCENARIO = Scenario()
