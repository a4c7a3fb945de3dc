"""The paper's experiments, short versions: files written, and the trends the paper claims."""

import csv

import pytest

from dvf_rt.experiments import EXPERIMENTS


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("experiments")
    rows = {name: exp.run(out, short=True, jobs=2) for name, exp in EXPERIMENTS.items()}
    return out, rows


def test_every_experiment_writes_csv_markdown_and_png(results):
    out, _ = results
    for name in EXPERIMENTS:
        for ext in ("csv", "md", "png"):
            assert (out / f"{name}.{ext}").stat().st_size > 0, (name, ext)
    with open(out / "fig5.csv") as f:
        assert next(csv.reader(f)) == ["omega_rad_s", "mode", "kp", "tte_mm", "rte_rad"]


def tte(rows, w, mode):
    return next(r[3] for r in rows if r[0] == w and r[1] == mode)


def test_fig5_tte_without_feedforward_grows_and_dft_beats_dc_beats_none(results):
    rows = results[1]["fig5"]
    assert tte(rows, 0.0, "none") < tte(rows, 20.0, "none") < tte(rows, 40.0, "none")
    assert tte(rows, 40.0, "dft") < tte(rows, 40.0, "dc") < tte(rows, 40.0, "none")


def test_the_forecast_over_commands_in_flight_carries_the_delay(results):
    rows = {(r[0], r[1]): r[2] for r in results[1]["delay"]}
    assert rows[(10.0, "dft")] < 1.1 * rows[(0.0, "dft")]
    assert rows[(10.0, "dc")] > 3 * rows[(0.0, "dc")]  # dc pays for the delay


def test_table2_double_geodesic_takes_the_shortest_path_and_rotation_is_shared(results):
    rows = {r[0]: r for r in results[1]["table2"]}
    path = {law: r[3] for law, r in rows.items()}
    assert path["double_geodesic"] < path["logarithmic"] < path["separate"]
    assert path["double_geodesic"] == pytest.approx(50.0, rel=1e-3)  # the straight line
    rte = [r[2] for r in rows.values()]
    assert max(rte) == pytest.approx(min(rte), rel=1e-9)


def test_fig4_k_p_sets_the_speed_of_convergence(results):
    settling = [r[1] for r in results[1]["fig4"]]
    assert all(a > b for a, b in zip(settling, settling[1:]))


def test_table5_the_operator_owns_the_preferred_directions(results):
    t = {r[0]: r[1:] for r in results[1]["table5"]}
    assert t["wz"][2] > 0.95 and t["vx"][3] > 0.95 and t["vy"][4] > 0.95
    assert abs(t["vz"][5]) < 0.5  # the controller owns the deforming direction


def test_table4_rte_grows_as_the_rt_ratio_falls(results):
    for intensity in ("low", "medium", "high"):
        rte = [r[4] for r in results[1]["table4"] if r[0] == intensity]  # ratios 4, 2, 1, 0.5
        assert all(a < b for a, b in zip(rte, rte[1:])), (intensity, rte)


def test_fig6_the_compliance_keeps_the_shaft_on_the_normal_under_a_pivot(results):
    rows = {r[0]: r for r in results[1]["fig6"]}
    assert rows["pivot"][2] < rows["force"][2]
