"""The names renamed to carry their frames (g -> X_WT, g_d -> X_WD, V_d -> V_WD, F_b -> F_T)
answer under their old names for one release, the same values, with a DeprecationWarning."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from dvf_rt import core
from dvf_rt.renamed import RenamedKeys

SPHERE = core.Sphere([0, 0, 0.0], 0.015)


def tool_pose():
    g = np.eye(4)
    g[:3, 3] = [0.002, 0.001, 0.0149]
    return g


def test_new_names_do_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ref = core.SurfaceTracker(SPHERE).update(tool_pose(), 0.0)
        assert ref.X_WD.shape == (4, 4) and ref.V_WD.shape == (6,)
        run = core.simulate(SPHERE, duration=0.01)
        assert all(k in run for k in ("X_WT", "X_WD", "V_WD"))
        ctrl = core.Controller(core.ControllerConfig())
        ctrl.update(tool_pose(), ref.X_WD, ref.V_WD, ref.screws, np.zeros(6), 0.005)
        ctrl.update(X_WT=tool_pose(), X_WD=ref.X_WD, V_WD=ref.V_WD, screws=ref.screws,
                    F_T=np.zeros(6), dt=0.005)  # fmt: skip


def test_a_reference_answers_to_g_d_and_v_d():
    ref = core.SurfaceTracker(SPHERE).update(tool_pose(), 0.0)
    with pytest.deprecated_call(match="Reference: g_d is deprecated, use X_WD"):
        np.testing.assert_array_equal(ref.g_d, ref.X_WD)
    with pytest.deprecated_call(match="Reference: V_d is deprecated, use V_WD"):
        np.testing.assert_array_equal(ref.V_d, ref.V_WD)
    curve = core.CircleCurve([0, 0, 0.0], [0, 0, 1.0], 0.01)
    hit = core.CurveSearch(curve).update(tool_pose(), 0.0)
    with pytest.deprecated_call(match="CurveReference: g_d"):
        np.testing.assert_array_equal(hit.g_d, hit.X_WD)


def test_a_cycle_output_answers_to_g_d_and_v_d():
    cycle = core.RtCycle(SPHERE, tool_pose())
    out = cycle.update(None, 0.0, np.zeros(6))
    with pytest.deprecated_call(match="CycleOutput: g_d"):
        np.testing.assert_array_equal(out.g_d, out.X_WD)
    with pytest.deprecated_call(match="CycleOutput: V_d"):
        np.testing.assert_array_equal(out.V_d, out.V_WD)


def test_simulate_answers_to_its_old_keys():
    run = core.simulate(SPHERE, duration=0.01)
    for old, new in (("g", "X_WT"), ("g_d", "X_WD"), ("V_d", "V_WD")):
        with pytest.deprecated_call(match=f"simulate: '{old}' is deprecated, use '{new}'"):
            assert run[old] is run[new]
    assert "g" not in run and "X_WT" in run
    with pytest.raises(KeyError):
        run["no such key"]


def test_the_law_takes_its_old_keywords():
    ref = core.SurfaceTracker(SPHERE).update(tool_pose(), 0.0)
    F = np.r_[0, 0, 0, 0.1, 0, 0]
    new = core.dvf_law(core.ControllerConfig(), tool_pose(), ref.X_WD, ref.V_WD, ref.screws, F)
    with pytest.deprecated_call(match="dvf_law"):
        old = core.dvf_law(core.ControllerConfig(), g=tool_pose(), g_d=ref.X_WD, V_d=ref.V_WD,
                           screws=ref.screws, F_b=F)  # fmt: skip
    np.testing.assert_array_equal(old.V_adm + old.V_fb + old.V_ff, new.V_adm + new.V_fb + new.V_ff)
    a, b = core.Controller(core.ControllerConfig()), core.Controller(core.ControllerConfig())
    with pytest.deprecated_call(match="Controller.update"):
        old = a.update(g=tool_pose(), g_d=ref.X_WD, V_d=ref.V_WD, screws=ref.screws, F_b=F,
                       dt=0.005)  # fmt: skip
    new = b.update(tool_pose(), ref.X_WD, ref.V_WD, ref.screws, F, 0.005)
    np.testing.assert_array_equal(old.V_cmd, new.V_cmd)


def test_renamed_keys_warn_once_per_read_and_refuse_unknown_keys():
    d = RenamedKeys({"X_WT": 1}, {"g": "X_WT"}, "load_run")
    with pytest.deprecated_call(match="load_run: 'g' is deprecated, use 'X_WT'"):
        assert d["g"] == 1
    assert d.get("g") is None and list(d) == ["X_WT"]
    with pytest.raises(KeyError):
        d["h"]
