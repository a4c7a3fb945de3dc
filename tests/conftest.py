"""Shared fixtures and strategies. Hypothesis runs derandomized: every run is the same."""

import numpy as np
import pytest
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

settings.register_profile(
    "dvf",
    derandomize=True,
    max_examples=200,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile("dvf")

finite = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)


def unit_vectors():
    """Unit 3-vectors, uniformly enough for property tests."""
    return (
        arrays(np.float64, 3, elements=finite)
        .filter(lambda v: np.linalg.norm(v) > 0.1)
        .map(lambda v: v / np.linalg.norm(v))
    )


def rotation_vectors(max_angle=np.pi - 1e-3, min_angle=0.0):
    """psi = angle * axis with angle in [min_angle, max_angle]."""
    return st.tuples(unit_vectors(), st.floats(min_angle, max_angle)).map(lambda t: t[0] * t[1])


def twists(max_angle=np.pi - 1e-3, scale=1.0):
    """6-vectors (psi, q) with |psi| <= max_angle and |q_i| <= scale."""
    return st.tuples(rotation_vectors(max_angle), arrays(np.float64, 3, elements=finite)).map(
        lambda t: np.concatenate([t[0], scale * t[1]])
    )


@pytest.fixture
def rng():
    return np.random.default_rng(20261212)
