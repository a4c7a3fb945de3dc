"""The arm the fixture acts on: its model (URDF -> KDL, with the limits a URDF lacks) and the
twist-to-joints solve (core.ArmModel, core.TwistToJoints). The default arm is the Franka
Emika Panda (data/panda.urdf: kinematics and inertias; data/panda_limits.json: the maker's
acceleration and jerk limits and where they come from)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from . import core

DATA = Path(__file__).resolve().parent / "data"
PANDA_URDF = DATA / "panda.urdf"
PANDA_LIMITS = DATA / "panda_limits.json"

__all__ = ["PANDA_LIMITS", "PANDA_URDF", "load_panda", "panda_ready"]


def _limits() -> dict:
    return json.loads(PANDA_LIMITS.read_text())


def load_panda(X_ET=None):
    """The Panda from its base (panda_link0, the world W) to the hand's TCP (panda_hand_tcp,
    the flange E here) with the tool X_ET on it (default: the TCP itself)."""
    limits = _limits()
    arm = core.ArmModel(
        str(PANDA_URDF),
        limits["base"],
        limits["tool"],
        np.array(limits["acceleration"]),
        np.array(limits["jerk"]),
        np.eye(4) if X_ET is None else X_ET,
    )
    if arm.joint_names != limits["joints"]:
        raise ValueError(
            f"{PANDA_LIMITS}: joints {limits['joints']} are not the URDF's {arm.joint_names}"
        )
    return arm


def panda_ready() -> np.ndarray:
    """The Panda's customary start pose [rad] (the maker's examples' 'ready')."""
    return np.array(_limits()["ready"])
