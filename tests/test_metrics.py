"""Metrics of eqs. 30-32 and Table 5 against numpy's own correlation."""

import numpy as np
import pytest

from dvf_rt.metrics import correlation_table, following_indices, rte, tte, vector_correlation


def test_tte_and_rte_are_rms():
    assert tte(np.array([3.0, 4.0])) == pytest.approx(np.sqrt(12.5))
    assert rte(np.array([0.0, 0.2, -0.2])) == pytest.approx(0.2 * np.sqrt(2 / 3))


def test_vector_correlation_is_pearson_of_the_stacked_components(rng):
    a = rng.normal(size=(500, 3))
    b = 0.7 * a + 0.3 * rng.normal(size=(500, 3))
    # eqs. 31-32 with a common mean per component equal Pearson's r of the centred stacks
    da, db = a - a.mean(0), b - b.mean(0)
    expected = np.corrcoef(da.ravel(), db.ravel())[0, 1]
    assert vector_correlation(a, b) == pytest.approx(expected, rel=1e-12)
    assert vector_correlation(a, 2 * a + 1) == pytest.approx(1.0)
    assert vector_correlation(a, -a) == pytest.approx(-1.0)
    assert np.isnan(vector_correlation(a, np.ones_like(a)))


def test_following_indices_split_rotation_and_translation(rng):
    F = rng.normal(size=(400, 6))
    V = np.hstack([F[:, :3], -F[:, 3:]])
    rfi, tfi = following_indices(V, F)
    assert rfi == pytest.approx(1.0) and tfi == pytest.approx(-1.0)


def test_correlation_table_matches_numpy(rng):
    F = rng.normal(size=(300, 6))
    V = F @ rng.normal(size=(6, 6)) + 0.1 * rng.normal(size=(300, 6))
    table = correlation_table(V, F)
    expected = np.corrcoef(V.T, F.T)[:6, 6:]
    np.testing.assert_allclose(table, expected, atol=1e-12)


def test_figure_titles_say_a_small_error_in_the_unit_that_shows_it():
    from dvf_rt.plot import angle_label, length_label

    assert length_label(4.1e-7) == "0.41 um" and length_label(9.2e-6) == "9.2 um"
    assert length_label(1.234e-3) == "1.23 mm" and length_label(float("nan")) == "n/a"
    assert angle_label(0.0017) == "1.7 mrad" and angle_label(0.05) == "0.05 rad"
