"""The LCM message contract: C++ and Python agree, every field has its unit, real udpm works."""

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dvf_rt import lcm_io, lcmtypes
from dvf_rt.channels import ENVIRONMENT_CHANNEL, JOINT_STATE_CHANNEL

LCM_DIR = Path(__file__).resolve().parents[1] / "lcm_types"
TYPES = [
    "command_t",
    "controller_config_t",
    "device_command_t",
    "ecg_t",
    "environment_t",
    "joint_state_t",
    "lcmt_panda_command",
    "lcmt_panda_status",
    "observation_t",
    "proxy_state_t",
    "status_t",
]


def test_every_lcm_file_is_generated_and_shipped():
    assert sorted(p.stem for p in LCM_DIR.glob("*.lcm")) == TYPES
    for name in TYPES:
        assert hasattr(lcmtypes, name)


def test_fingerprints_agree_between_cpp_and_python():
    cpp = lcm_io.cpp_fingerprints()
    assert sorted(cpp) == TYPES
    for name in TYPES:
        py = int.from_bytes(getattr(lcmtypes, name)._get_packed_fingerprint(), "big")
        assert cpp[name] == py, name


def test_types_were_generated_by_the_liblcm_generator():
    versions = lcm_io.lcm_versions()
    assert versions["lcm-gen"] == versions["liblcm"]


def field_lines(path):
    body = path.read_text().split("{", 1)[1]
    return [
        ln.strip()
        for ln in body.splitlines()
        if re.match(r"\s*(int8_t|int16_t|int32_t|int64_t|double|float|string|boolean|byte)\s", ln)
    ]


# The arm's contract is Drake's, field for field: it has utime first but no seq.
DRAKE_TYPES = ["lcmt_panda_command", "lcmt_panda_status"]


@pytest.mark.parametrize("name", TYPES)
def test_utime_first_seq_second_and_units_on_every_field(name):
    lines = field_lines(LCM_DIR / f"{name}.lcm")
    assert lines[0].startswith("int64_t utime;"), lines[0]
    if name not in DRAKE_TYPES:
        assert lines[1].startswith("int64_t seq;"), lines[1]
    for line in lines:
        if line.startswith("const "):
            continue
        assert re.search(r";\s*//\s*\[[^\]]+\]", line), f"{name}: no [unit] comment: {line}"


def sample(f, i):
    """Element i of sample field number f, as dvf-rt-lcm encode-samples writes it."""
    return f + i / 8


@pytest.fixture(scope="module")
def samples(tmp_path_factory):
    out = tmp_path_factory.mktemp("samples")
    lcm_io.run_tool("encode-samples", str(out))
    return {name: (out / f"{name}.bin").read_bytes() for name in TYPES}


def test_cpp_joint_state_decodes_in_python(samples):
    m = lcmtypes.joint_state_t.decode(samples["joint_state_t"])
    assert (m.utime, m.seq, m.num_joints, m.valid_mask) == (1700000000123456, 42, 6, 0x3F)
    assert list(m.position) == [sample(3, i) for i in range(6)]
    assert list(m.velocity) == [-sample(4, i) for i in range(6)]


def test_cpp_device_command_decodes_in_python(samples):
    m = lcmtypes.device_command_t.decode(samples["device_command_t"])
    assert (m.utime, m.seq, m.num_joints) == (1700000000123457, 42, 3)
    assert list(m.torque) == [-sample(3, i) / 100 for i in range(3)]


def test_cpp_environment_decodes_in_python(samples):
    m = lcmtypes.environment_t.decode(samples["environment_t"])
    assert (m.utime, m.seq, m.t_env, m.kind) == (1700000000200000, 7, 1.25, m.SPHERE)
    assert m.num_params == 4
    assert list(m.params) == [0.0, 0.0, 0.0, 0.015]
    assert list(m.dparams) == [0.0, 0.0, 0.0, 0.025]
    assert list(m.ddparams) == [0.0, 0.0, 0.0, -0.125]
    assert (m.sigma, m.confidence) == (0.0003, 8)


def test_cpp_imaging_messages_decode_in_python(samples):
    m = lcmtypes.observation_t.decode(samples["observation_t"])
    assert (m.utime, m.seq, m.utime_acquired, m.modality) == (
        1700000000900000,
        12,
        1700000000830000,
        "ultrasound",
    )
    assert (m.kind, m.sigma, m.num_points) == (m.SURFACE, 0.0003, 5)
    for field, f in (("x", 19), ("y", 20), ("z", 21)):
        assert list(getattr(m, field)) == [sample(f, i) for i in range(5)], field
    e = lcmtypes.ecg_t.decode(samples["ecg_t"])
    assert (e.utime, e.seq, e.utime_r_wave, e.heart_rate) == (
        1700000000950000,
        3,
        1700000000949000,
        72.5,
    )


def test_cpp_proxy_state_decodes_in_python(samples):
    m = lcmtypes.proxy_state_t.decode(samples["proxy_state_t"])
    assert (m.utime, m.seq, m.e_p, m.e_r, m.status) == (1700000000300000, 1001, 7.5, 8.5, 0x15)
    arrays = [
        ("p_WT", 2, 3),
        ("quat_WT", 3, 4),
        ("p_WD", 4, 3),
        ("quat_WD", 5, 4),
        ("log_e", 6, 6),
        ("F_T", 9, 6),
        ("V_WD", 10, 6),
        ("V_adm_T", 11, 6),
        ("V_fb_T", 12, 6),
        ("V_ff_T", 13, 6),
        ("V_cmd_T", 14, 6),
    ]
    for field, f, n in arrays:
        assert list(getattr(m, field)) == [sample(f, i) for i in range(n)], field
    assert (m.run_id, m.tick, m.t, m.safety, m.num_ticks) == (77, 1000, 1.0, 1, 5)
    assert list(m.joint_seq) == [100, 101, 102, 103, 104]
    assert list(m.t_joint) == [sample(16, i) for i in range(5)]
    assert list(m.t_env) == [sample(17, i) for i in range(5)]
    np.testing.assert_allclose(m.wake, [sample(18, i) / 1e4 for i in range(5)], rtol=1e-7)
    assert list(m.slept) == [0, 1, 0, 1, 0]
    assert m.schema == m.SCHEMA == 3
    assert (m.num_arrivals, list(m.arrival_stream), list(m.arrival_tick)) == (
        3,
        [0, 1, 2],
        [4, 3, 2],
    )
    assert list(m.arrival_seq) == [200, 201, 202]
    assert list(m.arrival_utime) == [1700000000300000 - i for i in range(3)]
    assert list(m.arrival_t_recv) == [sample(19, i) for i in range(3)]
    assert list(m.arrival_flags) == [0, 1, 0]
    assert m.arrivals_lost == 6
    assert m.wall_offset_ns == 1699999999876543210
    assert list(m.clock_policy) == [0, 1, 2, 0, 1]


def test_cpp_controller_config_decodes_in_python(samples):
    m = lcmtypes.controller_config_t.decode(samples["controller_config_t"])
    assert (m.utime, m.seq) == (1700000000400000, 3)
    assert (m.k_p, m.k_r, m.c_r, m.c_p) == (20.0, 4.0, 0.1, 0.1)
    assert (m.feedforward, m.law) == (m.FF_DFT, m.LAW_LOGARITHMIC)
    assert (m.v_max, m.w_max, m.a_max, m.alpha_max, m.blend_time) == (0.5, 3.0, 10.0, 60.0, 0.05)


def test_message_constants_are_the_cores_codes():
    """One source of truth: the LCM constants equal the C++ enums the core parses names into."""
    from dvf_rt import core

    m = lcmtypes.controller_config_t
    for name, const in [("none", m.FF_NONE), ("dc", m.FF_DC), ("dft", m.FF_DFT)]:
        assert core.ControllerConfig(feedforward=name).feedforward_code == const
    for name, const in [
        ("separate", m.LAW_SEPARATE),
        ("double_geodesic", m.LAW_DOUBLE_GEODESIC),
        ("logarithmic", m.LAW_LOGARITHMIC),
    ]:
        assert core.ControllerConfig(law=name).law_code == const
    e = lcmtypes.environment_t
    assert core.environment_kinds() == {
        "sphere": (e.SPHERE, 4),
        "plane": (e.PLANE, 6),
        "ellipsoid": (e.ELLIPSOID, 10),
        "circle": (e.CIRCLE, 7),
    }


def test_cpp_status_decodes_in_python(samples):
    m = lcmtypes.status_t.decode(samples["status_t"])
    assert (m.utime, m.seq, m.component, m.state) == (
        1700000000500000,
        9,
        "dvf-rt-daemon",
        m.DEGRADED,
    )
    assert (m.fault_flags, m.cycles, m.overruns, m.max_latency) == (5, 123456789012, 3, 1.5e-4)
    assert m.message == "stall 120 ms \u03bc"
    assert (m.run_id, m.safety, m.reason) == (77, m.SAFETY_HOLD, "joint stream stale")
    assert list(m.channel) == [JOINT_STATE_CHANNEL, ENVIRONMENT_CHANNEL]
    assert (list(m.received), list(m.dropped), list(m.rejected)) == ([10, 20], [1, 2], [3, 4])
    assert m.proxy_states_dropped == 12
    assert (m.authenticated, m.num_auth_reasons) == (1, 5)
    assert [list(r) for r in m.auth_refused] == [[1, 2, 3, 4, 5], [6, 7, 8, 9, 10]]


def test_cpp_command_decodes_in_python(samples):
    m = lcmtypes.command_t.decode(samples["command_t"])
    assert (m.utime, m.seq, m.command, m.run_id) == (1700000000600000, 2, m.ARM, 77)
    assert m.requester == "dvf-rt arm"


@pytest.mark.parametrize("name", DRAKE_TYPES)
def test_the_arm_contract_is_drakes_own(name):
    """Drake 1.51.1's wheel holds the types drake-franka-driver speaks: the same fingerprint
    (LCM's hash covers every field's name, type and dimensions), fields in the same order and
    the same constants."""
    import drake

    ours, theirs = getattr(lcmtypes, name), getattr(drake, name)
    assert ours._get_packed_fingerprint() == theirs._get_packed_fingerprint()
    assert list(ours.__slots__) == list(theirs.__slots__)
    constants = {k: v for k, v in vars(theirs).items() if isinstance(v, int) and k[0] != "_"}
    assert constants == {k: v for k, v in vars(ours).items() if isinstance(v, int) and k[0] != "_"}


def test_cpp_arm_messages_decode_with_drakes_types(samples):
    import drake

    s = drake.lcmt_panda_status.decode(samples["lcmt_panda_status"])
    assert (s.utime, s.num_joints, s.robot_utime) == (1700000000700000, 7, 123456789)
    arrays = [
        "joint_position",
        "joint_position_desired",
        "joint_velocity",
        "joint_velocity_desired",
        "joint_acceleration_desired",
        "joint_torque",
        "joint_torque_desired",
        "joint_torque_external",
    ]
    for f, field in enumerate(arrays, start=2):
        assert list(getattr(s, field)) == [sample(f, i) for i in range(7)], field
    assert (s.control_command_success_rate, s.robot_mode) == (0.98, s.kMove)
    assert s.control_mode == s.CONTROL_MODE_VELOCITY
    c = drake.lcmt_panda_command.decode(samples["lcmt_panda_command"])
    assert (c.utime, c.num_joint_position, c.num_joint_velocity, c.num_joint_torque) == (
        1700000000800000,
        0,
        7,
        0,
    )
    assert list(c.joint_velocity) == [-sample(4, i) for i in range(7)]
    assert c.control_mode_expected == drake.lcmt_panda_status.CONTROL_MODE_VELOCITY
    assert c.encode() == samples["lcmt_panda_command"]


def test_python_reencodes_cpp_bytes_identically(samples):
    for name in TYPES:
        cls = getattr(lcmtypes, name)
        assert cls.decode(samples[name]).encode() == samples[name], name


def test_udpm_round_trip_between_processes():
    result = lcm_io.loopback_selftest(count=5)
    assert result["round_trips"] == 5


def test_info_command_runs_the_self_test():
    done = subprocess.run(
        [sys.executable, "-m", "dvf_rt.cli", "info"], capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert "liblcm     1.3.1" in done.stdout
    assert "ok: 3 round trips Python -> C++ -> Python" in done.stdout


def test_the_message_names_the_modes_as_the_core_does():
    """controller_config_t's FF_* and LAW_* constants, as dvf-rt configure reads them, are the
    names the core's ControllerConfig takes, no more and no fewer."""
    import re

    import pytest

    from dvf_rt import core
    from dvf_rt.cli.configure import codes

    for field, prefix in (("feedforward", "FF_"), ("law", "LAW_")):
        with pytest.raises(ValueError) as refused:
            core.ControllerConfig(**{field: "?"})
        named = re.search(r"is not one of (.*)$", str(refused.value)).group(1).split(", ")
        assert set(named) == set(codes(prefix)), (field, named, codes(prefix))
