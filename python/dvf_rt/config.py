"""The built-in default scenario: the paper's beating-heart sphere experiment."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from . import core

# The Omni's joints at the start: a well-conditioned pose in the middle of its workspace.
DEVICE_START = np.array([0.0, 0.7, -1.0, 0.0, 0.5, 0.0])


@dataclass
class Scenario:
    """Beating-heart sphere r = r0 + dr sin(w t); the operator drags along x (inertial)."""

    r0: float = 0.015  # [m]
    dr: float = 0.005  # [m]
    w: float = 5.0  # [rad/s] deforming frequency
    center: tuple = (0.0, 0.0, 0.0)  # [m]
    k_p: float = 10.0  # [1/s]
    k_r: float = 1.0  # [-] R-T ratio
    c_r: float = 0.1  # [rad/(s N m)]
    c_p: float = 0.1  # [m/(s N)] (100 mm/s per N)
    feedforward: str = "dft"  # none | dc | dft
    law: str = "logarithmic"  # separate | double_geodesic | logarithmic
    duration: float = 10.0  # [s]
    haptic_rate: float = 1000.0  # [Hz]
    control_rate: float = 200.0  # [Hz]
    transport_delay: float = 0.0  # [s]
    wrench: str = "sinusoid"  # none | constant | sinusoid | figure8 | pivot | noise
    intensity: str = "medium"  # low | medium | high
    axis: tuple = (1.0, 0.0, 0.0)  # force direction or pivot axis
    frequency: float = 0.5  # [Hz] of the hand's motion
    force: float = 0.1  # [N] medium force amplitude
    # [N m] medium moment amplitude; default 0.5 on the proxy directly (c_r = 0.1 makes it
    # 0.05 rad/s), 0.002 through the device, whose passive gimbal transmits little moment
    # before it turns into its stops
    moment: float = -1.0
    seed: int = 0
    hand: str = "device"  # device: through the virtual Omni and the estimator | script
    settle: float = 1.0  # [s] left out of the metrics (the initial approach)
    start: tuple = field(default=(0.3, 0.0, 1.0))  # direction of the start from the centre

    def sphere(self) -> core.Sphere:
        return core.Sphere(np.asarray(self.center, float), self.r0, self.dr, self.w)

    def controller(self) -> core.ControllerConfig:
        return core.ControllerConfig(
            k_p=self.k_p,
            k_r=self.k_r,
            c_r=self.c_r,
            c_p=self.c_p,
            feedforward=self.feedforward,
            law=self.law,
        )

    def profile(self) -> core.WrenchProfile:
        moment = self.moment if self.moment >= 0 else (0.002 if self.hand == "device" else 0.5)
        return core.WrenchProfile(
            self.wrench,
            self.intensity,
            np.asarray(self.axis, float),
            self.frequency,
            force=self.force,
            moment=moment,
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
        g[:3, 3] = np.asarray(self.center, float) + (self.r0 + 0.002) * n
        return g

    def run(self) -> dict:
        if self.hand not in ("device", "script"):
            raise ValueError(f"Scenario: hand '{self.hand}' is not one of device, script")
        device = {}
        if self.hand == "device":
            from .device import load_model

            device = dict(device=load_model(), device_q0=DEVICE_START, seed=self.seed)
        return core.simulate(
            self.sphere(),
            duration=self.duration,
            haptic_rate=self.haptic_rate,
            control_rate=self.control_rate,
            transport_delay=self.transport_delay,
            g0=self.initial_pose(),
            controller=self.controller(),
            wrench=self.profile(),
            **device,
        )

    def as_dict(self) -> dict:
        return asdict(self)


DEFAULT_SCENARIO = Scenario()
