"""
dvf_rt core: SE(3) dynamic virtual fixture (C++, Eigen, Orocos KDL)
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['AUTH_REFUSALS', 'AUTH_TRAILER', 'ArmModel', 'ArmServo', 'ArmSim', 'CHANNELS', 'CONFIDENCE', 'CircleCurve', 'ControlTerms', 'Controller', 'ControllerConfig', 'ControllerOutput', 'Curve', 'CurveReference', 'CurveSearch', 'CycleOutput', 'DAEMON_STREAMS', 'DeviceModel', 'Ellipsoid', 'JointCommand', 'MeasuredEnvironment', 'MeasuredSurface', 'MovingPlane', 'OperatorArm', 'PolylineCurve', 'Proxy', 'ROLES', 'Reference', 'RtCycle', 'ServoModel', 'Sphere', 'Status', 'Surface', 'SurfaceTracker', 'TwistToJoints', 'VirtualDevice', 'Workspace', 'WrenchEstimate', 'WrenchEstimator', 'WrenchProfile', 'ad', 'adjoint', 'allowable_subspace', 'body_wrench', 'build_info', 'compliance_change_frame', 'compliance_from_screws', 'constrained_subspace', 'dexp_inv', 'dual_adjoint', 'dvf_law', 'environment_kinds', 'extrapolate', 'feedback_twist', 'hat', 'map_wrench_to_proxy', 'numerical_rank', 'rotation_from_rpy', 'screw_intersection', 'screw_rotation_about_line', 'screw_sum', 'screws_fixed_configuration', 'screws_line', 'screws_plane', 'screws_remote_center', 'screws_surface', 'screws_trajectory_tracking', 'se3_exp', 'se3_inv', 'se3_log', 'se3_norm', 'simulate', 'so3_exp', 'so3_left_jacobian', 'so3_left_jacobian_inv', 'so3_log', 'so3_project', 'status_names', 'unit_screw', 'unit_screw_at', 'vee']
class Status:
    """
    Run-time status flags (bit set).
    
    Members:
    
      OK
    
      NOT_CONVERGED
    
      AT_BOUNDARY
    
      NON_UNIQUE
    
      DEGENERATE_NORMAL
    
      ILL_CONDITIONED_NORMAL
    
      ROLL_AMBIGUOUS
    
      BAD_INPUT
    
      SPEED_LIMITED
    
      ACCEL_LIMITED
    
      BLENDING
    
      BAD_WRENCH
    
      SINGULAR
    
      REJECTED_SAMPLE
    
      GAP
    
      STALE
    
      UNSAFE_COMMAND
    
      BAD_TIMING
    
      PROXY_HELD
    
      HOLD
    
      JOINT_LIMITED
    
      ARM_SINGULAR
    
      LIMITS_INFEASIBLE
    
      TWIST_BENT
    
      ARM_STALE
    
      WORKSPACE
    """
    ACCEL_LIMITED: typing.ClassVar[Status]
    ARM_SINGULAR: typing.ClassVar[Status]
    ARM_STALE: typing.ClassVar[Status]
    AT_BOUNDARY: typing.ClassVar[Status]
    BAD_INPUT: typing.ClassVar[Status]
    BAD_TIMING: typing.ClassVar[Status]
    BAD_WRENCH: typing.ClassVar[Status]
    BLENDING: typing.ClassVar[Status]
    DEGENERATE_NORMAL: typing.ClassVar[Status]
    GAP: typing.ClassVar[Status]
    HOLD: typing.ClassVar[Status]
    ILL_CONDITIONED_NORMAL: typing.ClassVar[Status]
    JOINT_LIMITED: typing.ClassVar[Status]
    LIMITS_INFEASIBLE: typing.ClassVar[Status]
    NON_UNIQUE: typing.ClassVar[Status]
    NOT_CONVERGED: typing.ClassVar[Status]
    OK: typing.ClassVar[Status]
    PROXY_HELD: typing.ClassVar[Status]
    REJECTED_SAMPLE: typing.ClassVar[Status]
    ROLL_AMBIGUOUS: typing.ClassVar[Status]
    SINGULAR: typing.ClassVar[Status]
    SPEED_LIMITED: typing.ClassVar[Status]
    STALE: typing.ClassVar[Status]
    TWIST_BENT: typing.ClassVar[Status]
    UNSAFE_COMMAND: typing.ClassVar[Status]
    WORKSPACE: typing.ClassVar[Status]
    __members__: typing.ClassVar[dict[str, Status]]
    @typing.overload
    def __and__(self, other: Status) -> int:
        ...
    @typing.overload
    def __and__(self, other: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    @typing.overload
    def __eq__(self, other: Status) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.SupportsInt | typing.SupportsIndex) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    @typing.overload
    def __ge__(self, other: Status) -> bool:
        ...
    @typing.overload
    def __ge__(self, other: typing.SupportsInt | typing.SupportsIndex) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    @typing.overload
    def __gt__(self, other: Status) -> bool:
        ...
    @typing.overload
    def __gt__(self, other: typing.SupportsInt | typing.SupportsIndex) -> bool:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    def __invert__(self) -> typing.Any:
        ...
    @typing.overload
    def __le__(self, other: Status) -> bool:
        ...
    @typing.overload
    def __le__(self, other: typing.SupportsInt | typing.SupportsIndex) -> bool:
        ...
    @typing.overload
    def __lt__(self, other: Status) -> bool:
        ...
    @typing.overload
    def __lt__(self, other: typing.SupportsInt | typing.SupportsIndex) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: Status) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.SupportsInt | typing.SupportsIndex) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    @typing.overload
    def __or__(self, other: Status) -> int:
        ...
    @typing.overload
    def __or__(self, other: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    @typing.overload
    def __rand__(self, other: Status) -> int:
        ...
    @typing.overload
    def __rand__(self, other: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    def __repr__(self) -> str:
        ...
    @typing.overload
    def __ror__(self, other: Status) -> int:
        ...
    @typing.overload
    def __ror__(self, other: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    @typing.overload
    def __rxor__(self, other: Status) -> int:
        ...
    @typing.overload
    def __rxor__(self, other: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @typing.overload
    def __xor__(self, other: Status) -> int:
        ...
    @typing.overload
    def __xor__(self, other: typing.SupportsInt | typing.SupportsIndex) -> int:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class Curve:
    """
    A time-varying curve g_r(lam, t) in SE(3); subclass and define pose(lam, t) (tangent and velocity default to finite differences).
    """
    def __init__(self, lambda_min: typing.SupportsFloat | typing.SupportsIndex, lambda_max: typing.SupportsFloat | typing.SupportsIndex, periodic: bool) -> None:
        ...
    def pose(self, lam: typing.SupportsFloat | typing.SupportsIndex, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    def tangent(self, lam: typing.SupportsFloat | typing.SupportsIndex, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        V_t = (dg_r/dlam) g_r^-1, eq. 13.
        """
    def velocity(self, lam: typing.SupportsFloat | typing.SupportsIndex, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        V_d = (dg_r/dt) g_r^-1, eq. 12.
        """
    def wrap(self, lam: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        lam wrapped (periodic) or clamped into range.
        """
    @property
    def lambda_max(self) -> float:
        ...
    @property
    def lambda_min(self) -> float:
        ...
    @property
    def periodic(self) -> bool:
        ...
class CircleCurve(Curve):
    """
    Circle of radius r0 + dr sin(w t); frame x radial, z normal.
    """
    def __init__(self, center: typing.Any, normal: typing.Any, r0: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0, w: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
class PolylineCurve(Curve):
    """
    Piecewise geodesic through waypoints (n, 4, 4), translated as a whole by amplitude sin(w t).
    """
    def __init__(self, waypoints: typing.Any, closed: bool = False, amplitude: typing.Any = ..., w: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
class CurveReference:
    @property
    def V_WD(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        [rad/s, m/s] its velocity, spatial (eq. 12)
        """
    @property
    def V_d(self) -> ...:
        """
        Deprecated: V_WD.
        """
    @property
    def V_t(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def X_WD(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        the reference pose on the curve
        """
    @property
    def distance(self) -> float:
        ...
    @property
    def evaluations(self) -> int:
        ...
    @property
    def g_d(self) -> ...:
        """
        Deprecated: X_WD.
        """
    @property
    def lam(self) -> float:
        ...
    @property
    def status(self) -> int:
        ...
class CurveSearch:
    """
    Nearest reference on a curve, eq. 14.
    """
    def __init__(self, curve: Curve, grid: typing.SupportsInt | typing.SupportsIndex = 256, max_evaluations: typing.SupportsInt | typing.SupportsIndex = 64, tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-12) -> None:
        ...
    def initialize(self, g: typing.Any, t: typing.SupportsFloat | typing.SupportsIndex) -> CurveReference:
        """
        Global traversal over lambda.
        """
    def update(self, g: typing.Any, t: typing.SupportsFloat | typing.SupportsIndex) -> CurveReference:
        """
        Local search warm-started from the last lambda.
        """
    @property
    def initialized(self) -> bool:
        ...
class Surface:
    """
    Implicit surface f(x, t) = 0 (f > 0 outside); subclass and define value(x, t), optionally gradient and hessian.
    """
    def __init__(self) -> None:
        ...
    def closest_point(self, p: typing.Any, t: typing.SupportsFloat | typing.SupportsIndex, guess: typing.Any = None, fallback_normal: typing.Any = ...) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], int]:
        """
        (foot, unit normal, status) of the point of the surface nearest p.
        """
    def gradient(self, x: typing.Any, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    def hessian(self, x: typing.Any, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        ...
    def state(self, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Any:
        """
        The surface at t as measured state (kind, t_env, params, dparams, ddparams: environment_t's layout), exact derivatives; None for a surface without one.
        """
    def value(self, x: typing.Any, t: typing.SupportsFloat | typing.SupportsIndex) -> float:
        ...
class Sphere(Surface):
    """
    Sphere of radius r0 + dr sin(w t), fixed centre.
    """
    def __init__(self, center: typing.Any, r0: typing.SupportsFloat | typing.SupportsIndex, dr: typing.SupportsFloat | typing.SupportsIndex = 0.0, w: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    def radius(self, t: typing.SupportsFloat | typing.SupportsIndex) -> float:
        ...
class MovingPlane(Surface):
    """
    Plane through point + amplitude sin(w t) n, unit normal n.
    """
    def __init__(self, point: typing.Any, normal: typing.Any, amplitude: typing.SupportsFloat | typing.SupportsIndex = 0.0, w: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
class Ellipsoid(Surface):
    """
    Ellipsoid with principal axes R and semi-axes a0 + da sin(w t).
    """
    def __init__(self, center: typing.Any, R: typing.Any, a0: typing.Any, da: typing.Any = ..., w: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
class MeasuredSurface(Surface):
    """
    A surface known only as measured state, extrapolated to any t by its derivatives: p(t) = p + dp (t - t_env) + ddp (t - t_env)^2 / 2.
    """
    def __init__(self, kind: str, t_env: typing.SupportsFloat | typing.SupportsIndex, params: typing.Any, dparams: typing.Any = None, ddparams: typing.Any = None) -> None:
        ...
    def set_state(self, kind: str, t_env: typing.SupportsFloat | typing.SupportsIndex, params: typing.Any, dparams: typing.Any = None, ddparams: typing.Any = None) -> bool:
        """
        Replaces the state (the kind may change).
        """
class MeasuredEnvironment:
    """
    The environment as the daemon knows it: the surface or circle the latest state describes (the kind may change), as a reference source for RtCycle. Each state's third derivative is the change of ddparams since the previous state of its kind over their time apart (at most JERK_SPAN [s]; else none; the same state set again keeps its own).
    """
    JERK_SPAN: typing.ClassVar[float] = 0.0125
    def __init__(self) -> None:
        ...
    def freeze(self, until: typing.SupportsFloat | typing.SupportsIndex, standoff: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        The constraint stops where the newest state puts it at `until` [s], with zero rates, until the next state (the daemon's freeze on a stale environment), offset by `standoff` [m] along its normal (its retract).
        """
    def params(self, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        The newest state's parameters at t, by its third-order polynomial, as the daemon extrapolates them (environment_t's layout per kind; a freeze does not change them).
        """
    def reference(self, g: typing.Any, t: typing.SupportsFloat | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"], int]:
        """
        (g_d, V_d, status): the reference for the tool pose g at t (warm-started).
        """
    def set_state(self, kind: str, t_env: typing.SupportsFloat | typing.SupportsIndex, params: typing.Any, dparams: typing.Any = None, ddparams: typing.Any = None) -> bool:
        ...
    @property
    def frozen(self) -> bool:
        ...
    @property
    def kind(self) -> str:
        ...
class Reference:
    """
    X_WD, V_WD (eq. 12), allowable screws, status.
    """
    @property
    def V_WD(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        [rad/s, m/s] its velocity, spatial (eq. 12)
        """
    @property
    def V_d(self) -> ...:
        """
        Deprecated: V_WD.
        """
    @property
    def X_WD(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        the reference pose g_d
        """
    @property
    def g_d(self) -> ...:
        """
        Deprecated: X_WD.
        """
    @property
    def screws(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]"]:
        ...
    @property
    def status(self) -> int:
        ...
class SurfaceTracker:
    """
    Reference on a surface, eq. 15: foot point, normal as z, nearest roll.
    """
    def __init__(self, surface: Surface) -> None:
        ...
    def update(self, g: typing.Any, t: typing.SupportsFloat | typing.SupportsIndex) -> Reference:
        ...
class ArmModel:
    """
    An arm from a URDF (KDL): the chain from `base` to `tool_link`, the tool X_ET on it, and the acceleration [rad/s^2] and jerk [rad/s^3] limits a URDF lacks.
    """
    def __init__(self, urdf_path: str, base: str, tool_link: str, acceleration: typing.Any, jerk: typing.Any, X_ET: typing.Any = ...) -> None:
        ...
    def tool_jacobian(self, q: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, n]"]:
        """
        The tool's body Jacobian J_T (V^b_T = J_T qd, rotation first).
        """
    def tool_pose(self, q: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        X_WT = FK(q) X_ET, 4 x 4.
        """
    @property
    def X_ET(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def acceleration(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def dof(self) -> int:
        ...
    @property
    def jerk(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def joint_names(self) -> list[str]:
        ...
    @property
    def lower(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def upper(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def velocity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class JointCommand:
    """
    One tick's joint velocities.
    """
    @property
    def bend(self) -> float:
        """
        |J qd off the line of V| / |V|
        """
    @property
    def qd(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        [rad/s]
        """
    @property
    def saturated(self) -> int:
        """
        joints at a bound
        """
    @property
    def scale(self) -> float:
        """
        s: J_T qd = s V_T
        """
    @property
    def scale_cap(self) -> float:
        """
        the largest s that can still level off at 1 (the jerk limits)
        """
    @property
    def status(self) -> int:
        ...
class TwistToJoints:
    """
    The tool's twist to joint velocities by saturation in the null space: the twist's direction kept, its magnitude scaled to the joints' limits this tick.
    """
    DEFAULTS: typing.ClassVar[dict] = {'position_margin': 0.001, 'direction_tolerance': 1e-06, 'singular_threshold': 0.001, 'centering_accel': 0.5, 'centering_gain': 0.5, 'dt': 0.001}
    def __init__(self, arm: ArmModel, dt: typing.SupportsFloat | typing.SupportsIndex = 0.001, centering_gain: typing.SupportsFloat | typing.SupportsIndex = 0.5, centering_accel: typing.SupportsFloat | typing.SupportsIndex = 0.5, singular_threshold: typing.SupportsFloat | typing.SupportsIndex = 0.001, direction_tolerance: typing.SupportsFloat | typing.SupportsIndex = 1e-06, position_margin: typing.SupportsFloat | typing.SupportsIndex = 0.001) -> None:
        ...
    def solve(self, J_T: typing.Any, q: typing.Any, qd_prev: typing.Any, qdd_prev: typing.Any, V_T: typing.Any) -> JointCommand:
        """
        This tick's command (a copy).
        """
    @property
    def lower_bound(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        this tick's velocity bounds [rad/s]
        """
    @property
    def upper_bound(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class ArmServo:
    """
    A simulated arm's joint servo and interface (sim/arm_sim.hpp): rate [Hz], integration substeps, bandwidth [Hz] and damping ratio, command delay [s], command low-pass cutoff [Hz] (0: none), encoder step [rad] (0: exact).
    """
    DEFAULTS: typing.ClassVar[dict] = {'quantization': 0.0, 'filter_cutoff': 0.0, 'delay': 0.001, 'damping_ratio': 1.0, 'bandwidth': 20.0, 'substeps': 4, 'rate': 1000.0}
    def __init__(self, rate: typing.SupportsFloat | typing.SupportsIndex = 1000.0, substeps: typing.SupportsInt | typing.SupportsIndex = 4, bandwidth: typing.SupportsFloat | typing.SupportsIndex = 20.0, damping_ratio: typing.SupportsFloat | typing.SupportsIndex = 1.0, delay: typing.SupportsFloat | typing.SupportsIndex = 0.001, filter_cutoff: typing.SupportsFloat | typing.SupportsIndex = 0.0, quantization: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    @property
    def bandwidth(self) -> float:
        ...
    @property
    def damping_ratio(self) -> float:
        ...
    @property
    def delay(self) -> float:
        ...
    @property
    def filter_cutoff(self) -> float:
        ...
    @property
    def quantization(self) -> float:
        ...
    @property
    def rate(self) -> float:
        ...
    @property
    def substeps(self) -> int:
        ...
class ServoModel:
    """
    An arm's joint servo as the dft forecast sees it (control/servo_model.hpp): bandwidth [Hz] (0: infinite), command delay [s], command low-pass cutoff [Hz] (0: none); all zero: a perfect servo.
    """
    DEFAULTS: typing.ClassVar[dict] = {'filter_cutoff': 0.0, 'delay': 0.0, 'bandwidth': 0.0}
    def __init__(self, bandwidth: typing.SupportsFloat | typing.SupportsIndex = 0.0, delay: typing.SupportsFloat | typing.SupportsIndex = 0.0, filter_cutoff: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        ...
    @property
    def bandwidth(self) -> float:
        ...
    @property
    def delay(self) -> float:
        ...
    @property
    def filter_cutoff(self) -> float:
        ...
class Workspace:
    """
    The box an arm's tool keeps (arm/workspace.hpp): lower and upper [m] of its origin in W (None: unbounded), the margin [m] the commands keep inside its faces, the deceleration [m/s^2] the twist is scaled down to stop it with (WORKSPACE).
    """
    DEFAULTS: typing.ClassVar[dict] = {'deceleration': 1.0, 'margin': 0.0005}
    def __init__(self, lower: typing.Any = None, upper: typing.Any = None, margin: typing.SupportsFloat | typing.SupportsIndex = 0.0005, deceleration: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        ...
    def scale(self, p_W: typing.Any, pd_W: typing.Any, dt: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        The largest s in [0, 1] for the twist whose origin velocity is pd_W [m/s] at p_W [m]: from s the tool could still stop before each face.
        """
    @property
    def bounded(self) -> bool:
        ...
    @property
    def deceleration(self) -> float:
        ...
    @property
    def lower(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def margin(self) -> float:
        ...
    @property
    def upper(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
class ArmSim:
    """
    A simulated arm behind a joint velocity interface: the model's forward dynamics under a decentralised joint servo (sim/arm_sim.hpp), the command stream checked against the limits as a maker's driver does.
    """
    REFLEXES: typing.ClassVar[dict] = {'position': 1, 'velocity': 2, 'acceleration': 4, 'jerk': 8, 'bad_command': 16, 'user_stop': 32}
    def __init__(self, arm: ArmModel, q0: typing.Any, servo: ArmServo = ...) -> None:
        ...
    def recover(self) -> None:
        """
        Error recovery: the reflex cleared, at rest.
        """
    def step(self, qd_c: typing.Any = None) -> None:
        """
        One period: the velocity command [rad/s] that arrived (None: the last one held).
        """
    def stop_by_user(self) -> None:
        """
        The user stop pressed: stopped as for a reflex until recover().
        """
    @property
    def blocked(self) -> bool:
        """
        A fault: blocked, the joints stay where they are while the servo's reference goes on.
        """
    @blocked.setter
    def blocked(self, arg1: bool) -> None:
        ...
    @property
    def measured_position(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        [rad] the encoders' reading
        """
    @property
    def q(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        [rad] true joints
        """
    @property
    def q_desired(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        [rad] the servo's reference
        """
    @property
    def qd(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        [rad/s]
        """
    @property
    def qd_desired(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        [rad/s]
        """
    @property
    def qdd_desired(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        [rad/s^2]
        """
    @property
    def reflex(self) -> int:
        """
        REFLEXES bits; 0 while moving
        """
    @property
    def time(self) -> float:
        """
        [s]
        """
    @property
    def torque(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        [N m] the servo's, gravity excluded
        """
class ControllerConfig:
    """
    Gains, modes and limits of the DVF controller (eqs. 19, 23).
    """
    def __init__(self, k_p: typing.SupportsFloat | typing.SupportsIndex = 10.0, k_r: typing.SupportsFloat | typing.SupportsIndex = 1.0, c_r: typing.SupportsFloat | typing.SupportsIndex = 0.1, c_p: typing.SupportsFloat | typing.SupportsIndex = 0.1, feedforward: str = 'dft', law: str = 'logarithmic', v_max: typing.SupportsFloat | typing.SupportsIndex = 0.5, w_max: typing.SupportsFloat | typing.SupportsIndex = 10.0, a_max: typing.SupportsFloat | typing.SupportsIndex = 20.0, alpha_max: typing.SupportsFloat | typing.SupportsIndex = 400.0, blend_time: typing.SupportsFloat | typing.SupportsIndex = 0.05) -> None:
        ...
    def problem(self, period: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Any:
        """
        What is wrong with it for a control period [s] (None: nothing).
        """
    @property
    def a_max(self) -> float:
        """
        [m/s^2]
        """
    @property
    def alpha_max(self) -> float:
        """
        [rad/s^2]
        """
    @property
    def blend_time(self) -> float:
        """
        [s]
        """
    @property
    def c_p(self) -> float:
        """
        [m/(s N)]
        """
    @property
    def c_r(self) -> float:
        """
        [rad/(s N m)]
        """
    @property
    def feedforward(self) -> str:
        ...
    @property
    def feedforward_code(self) -> int:
        ...
    @property
    def k_p(self) -> float:
        """
        [1/s]
        """
    @property
    def k_r(self) -> float:
        """
        [-]
        """
    @property
    def law(self) -> str:
        ...
    @property
    def law_code(self) -> int:
        ...
    @property
    def v_max(self) -> float:
        """
        [m/s]
        """
    @property
    def w_max(self) -> float:
        """
        [rad/s]
        """
class ControlTerms:
    @property
    def V_adm(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def V_fb(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def V_ff(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def e_p(self) -> float:
        ...
    @property
    def e_r(self) -> float:
        ...
    @property
    def log_e(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
class ControllerOutput:
    @property
    def V_cmd(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def status(self) -> int:
        ...
    @property
    def terms(self) -> ControlTerms:
        ...
class Controller:
    """
    The law with limits and bumpless transfer.
    """
    def __init__(self, config: ControllerConfig, period: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> None:
        """
        With the control period [s] the gains must satisfy k_p max(k_r, 1) period < 2.
        """
    def configure(self, config: ControllerConfig) -> bool:
        """
        Run-time change of gains and modes; blends over blend_time. False if refused.
        """
    def reset(self, V: typing.Any = ...) -> None:
        """
        The last command becomes V (at rest by default).
        """
    def stop(self, dt: typing.SupportsFloat | typing.SupportsIndex) -> ControllerOutput:
        """
        HOLD: the stop ramp from the last command.
        """
    @typing.overload
    def update(self, X_WT: typing.Any, X_WD: typing.Any, V_WD: typing.Any, screws: typing.Any, F_T: typing.Any, dt: typing.SupportsFloat | typing.SupportsIndex) -> ControllerOutput:
        """
        One control cycle of eq. 19 within the limits (tool pose, reference and its spatial velocity, allowable screws (m, 6), tool-frame wrench, period [s]).
        """
    @typing.overload
    def update(self, g: typing.Any, g_d: typing.Any, V_d: typing.Any, screws: typing.Any, F_b: typing.Any, dt: typing.SupportsFloat | typing.SupportsIndex) -> ControllerOutput:
        """
        Deprecated keywords.
        """
    @property
    def config(self) -> ControllerConfig:
        ...
    @property
    def last_command(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
class Proxy:
    """
    Admittance proxy, g_{k+1} = g_k exp(V^b dt) (eq. 28).
    """
    def __init__(self, g0: typing.Any = ...) -> None:
        ...
    def run(self, V_b: typing.Any, dt: typing.SupportsFloat | typing.SupportsIndex, steps: typing.SupportsInt | typing.SupportsIndex) -> int:
        """
        steps x step(V_b, dt); their flags.
        """
    def step(self, V_b: typing.Any, dt: typing.SupportsFloat | typing.SupportsIndex) -> int:
        """
        One step; returns its status (a refused step leaves the pose as it was).
        """
    @property
    def pose(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
class WrenchProfile:
    """
    A scripted manual wrench.
    """
    DEFAULTS: typing.ClassVar[dict] = {'seed': 0, 'noise_cutoff': 2.0, 'moment': 0.5, 'force': 0.1, 'frequency': 0.5, 'axis': (1.0, 0.0, 0.0), 'intensity': 'medium', 'kind': 'sinusoid'}
    INTENSITIES: typing.ClassVar[tuple] = ('low', 'medium', 'high')
    KINDS: typing.ClassVar[tuple] = ('none', 'constant', 'sinusoid', 'figure8', 'pivot', 'noise', 'figure8_twist', 'circle')
    def __init__(self, kind: str = 'sinusoid', intensity: str = 'medium', axis: typing.Any = ..., frequency: typing.SupportsFloat | typing.SupportsIndex = 0.5, force: typing.SupportsFloat | typing.SupportsIndex = 0.1, moment: typing.SupportsFloat | typing.SupportsIndex = 0.5, noise_cutoff: typing.SupportsFloat | typing.SupportsIndex = 2.0, seed: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        ...
    def samples(self, duration: typing.SupportsFloat | typing.SupportsIndex, rate: typing.SupportsFloat | typing.SupportsIndex, g_d: typing.Any = ...) -> numpy.typing.NDArray[numpy.float64]:
        """
        (n, 6) samples (m, f) at the tip in world axes, with a fixed reference frame g_d.
        """
    @property
    def intensity(self) -> str:
        ...
    @property
    def kind(self) -> str:
        ...
class OperatorArm:
    """
    The operator's arm on a device's stylus: a spring [N/m] back to where it started, which keeps a scripted hand in the device's reach.
    """
    DEFAULTS: typing.ClassVar[dict] = {'stiffness': 2.0}
    def __init__(self, start: typing.Any, stiffness: typing.SupportsFloat | typing.SupportsIndex = 2.0) -> None:
        ...
    def stylus_wrench(self, F_W_script: typing.Any, X_WS: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        The same in the stylus frame (the device's F_b).
        """
    def world_wrench(self, F_W_script: typing.Any, X_WS: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        (m, f) at the tip, world axes: the script's less the spring at the stylus pose.
        """
    @property
    def start(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def stiffness(self) -> float:
        ...
class DeviceModel:
    """
    A device chain from a URDF, kinematics and dynamics by Orocos KDL.
    """
    def __init__(self, urdf_path: str, base: str = 'base', tip: str = 'stylus') -> None:
        ...
    def coriolis(self, q: typing.Any, qd: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        The vector C(q, qd) qd.
        """
    def fk(self, q: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        4x4 stylus pose in the base frame.
        """
    def friction_torque(self, qd: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        b qd + f_c tanh(qd / 0.01).
        """
    def gravity(self, q: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        G(q) of M qdd + C qd + G = tau.
        """
    def jacobian(self, q: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, n]"]:
        """
        6 x n spatial Jacobian, rotation first: V^s = J qd.
        """
    def mass_matrix(self, q: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    def momentum(self, q: typing.Any, qd: typing.Any) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
        """
        (M(q) qd, C(q, qd)^T qd) by one recursive pass over the chain (exact).
        """
    @property
    def damping(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def dof(self) -> int:
        ...
    @property
    def friction(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def joint_names(self) -> list[str]:
        ...
    @property
    def lower(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def upper(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def velocity_limit(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class WrenchEstimate:
    @property
    def F_B(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def F_S(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        ...
    @property
    def X_BS(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def status(self) -> int:
        ...
    @property
    def t(self) -> float:
        ...
class WrenchEstimator:
    """
    The manual wrench from joints, eq. 29.
    """
    DEFAULTS: typing.ClassVar[dict] = {'encoder_step': 0.0001, 'friction_window': 60, 'velocity_window': 21, 'observer_gain': 300.0, 'mode': 'sg', 'max_speed_factor': 5.0, 'decay_time': 0.02, 'max_gap': 0.02, 'compensate_friction': True, 'singular_threshold': 0.05, 'damping': 0.05, 'length_scale': 0.1, 'order': 4, 'window': 41, 'downsample': 5, 'sample_rate': 1000.0}
    def __init__(self, model: DeviceModel, sample_rate: typing.SupportsFloat | typing.SupportsIndex = 1000.0, downsample: typing.SupportsInt | typing.SupportsIndex = 5, window: typing.SupportsInt | typing.SupportsIndex = 41, order: typing.SupportsInt | typing.SupportsIndex = 4, length_scale: typing.SupportsFloat | typing.SupportsIndex = 0.1, damping: typing.SupportsFloat | typing.SupportsIndex = 0.05, singular_threshold: typing.SupportsFloat | typing.SupportsIndex = 0.05, compensate_friction: bool = True, max_gap: typing.SupportsFloat | typing.SupportsIndex = 0.02, decay_time: typing.SupportsFloat | typing.SupportsIndex = 0.02, max_speed_factor: typing.SupportsFloat | typing.SupportsIndex = 5.0, mode: str = 'sg', observer_gain: typing.SupportsFloat | typing.SupportsIndex = 300.0, velocity_window: typing.SupportsInt | typing.SupportsIndex = 21, friction_window: typing.SupportsInt | typing.SupportsIndex = 60, encoder_step: typing.SupportsFloat | typing.SupportsIndex = 0.0001) -> None:
        ...
    def estimate(self, t: typing.SupportsFloat | typing.SupportsIndex) -> WrenchEstimate:
        ...
    def push(self, t: typing.SupportsFloat | typing.SupportsIndex, q: typing.Any) -> int:
        """
        One joint sample; returns its status flags.
        """
    @property
    def counters(self) -> dict:
        ...
    @property
    def delay(self) -> float:
        ...
    @property
    def mode(self) -> str:
        ...
class VirtualDevice:
    """
    Forward dynamics of the device (KDL ChainFdSolver_RNE).
    """
    DEFAULTS: typing.ClassVar[dict] = {'ripple_period': 0.1, 'ripple': 0.0, 'stribeck_velocity': 0.05, 'stribeck': 0.0, 'compensation_scale': 1.0, 'compensation': 'own', 'seed': 0, 'noise': 0.0, 'quantization': 0.0001, 'substeps': 2, 'rate': 1000.0}
    def __init__(self, model: DeviceModel, q0: typing.Any, rate: typing.SupportsFloat | typing.SupportsIndex = 1000.0, substeps: typing.SupportsInt | typing.SupportsIndex = 2, quantization: typing.SupportsFloat | typing.SupportsIndex = 0.0001, noise: typing.SupportsFloat | typing.SupportsIndex = 0.0, seed: typing.SupportsInt | typing.SupportsIndex = 0, compensation: str = 'own', nominal: DeviceModel = None, compensation_scale: typing.SupportsFloat | typing.SupportsIndex = 1.0, stribeck: typing.SupportsFloat | typing.SupportsIndex = 0.0, stribeck_velocity: typing.SupportsFloat | typing.SupportsIndex = 0.05, ripple: typing.SupportsFloat | typing.SupportsIndex = 0.0, ripple_period: typing.SupportsFloat | typing.SupportsIndex = 0.1) -> None:
        """
        The unit `model`; its gravity compensated by its own model (own), by `nominal`'s times compensation_scale (nominal: a driver with the shipped URDF), or not at all (none); Stribeck and a position ripple added to its friction (relative to its Coulomb level; the estimator's model has neither).
        """
    def measured(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def run(self, profile: WrenchProfile, duration: typing.SupportsFloat | typing.SupportsIndex) -> dict:
        """
        Run at the device's rate under a scripted hand (world axes at the stylus); per sample: t, true and measured joints, the applied wrench (stylus frame F_S, about the base origin F_B), the stylus pose X_BS.
        """
    @typing.overload
    def step(self, F_b: typing.Any) -> None:
        """
        One sample period under the stylus-frame wrench F_b = (m, f).
        """
    @typing.overload
    def step(self, F_b: typing.Any, tau_m: typing.Any) -> None:
        """
        The same with the motors applying tau_m [N m] (one per joint) instead of the gravity compensation.
        """
    def stylus_pose(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def q(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def qd(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def time(self) -> float:
        ...
class CycleOutput:
    """
    One tick of the real-time cycle.
    """
    @property
    def F_T(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        [N m, N] manual wrench the law saw, tool frame
        """
    @property
    def V_WD(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        [rad/s, m/s] its velocity, spatial (eq. 12)
        """
    @property
    def V_cmd_T(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        command the proxy (the arm's joints) executes this tick
        """
    @property
    def V_d(self) -> ...:
        """
        Deprecated: V_WD.
        """
    @property
    def V_law_T(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
        """
        the latest control cycle's command, before the delay line
        """
    @property
    def X_WD(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        the latest control cycle's reference pose (at t_ref)
        """
    @property
    def X_WT(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        """
        proxy pose at the start of the tick (what the law saw)
        """
    @property
    def arm_bend(self) -> float:
        """
        the bend when TWIST_BENT
        """
    @property
    def arm_scale(self) -> float:
        """
        J_T qd_arm = arm_scale V (with an arm)
        """
    @property
    def control_ran(self) -> bool:
        ...
    @property
    def estimate(self) -> WrenchEstimate:
        ...
    @property
    def g_d(self) -> ...:
        """
        Deprecated: X_WD.
        """
    @property
    def qd_arm(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        [rad/s] with an arm: the joint command
        """
    @property
    def status(self) -> int:
        ...
    @property
    def t(self) -> float:
        """
        [s] run-relative time of the tick
        """
    @property
    def t_ref(self) -> float:
        ...
    @property
    def terms(self) -> ControlTerms:
        ...
    @property
    def tick(self) -> int:
        ...
class RtCycle:
    """
    The real-time cycle shared by simulate, the daemon and replay: estimator, DVF step at the control rate, transport delay, proxy; or, given an arm, the fixture on its measured tool, commanding its joints.
    """
    DEFAULTS: typing.ClassVar[dict] = {'force_scale': 1.0, 'transport_delay': 0.0, 'control_rate': 200.0, 'haptic_rate': 1000.0}
    def __init__(self, environment: typing.Any, X_WT0: typing.Any = None, controller: ControllerConfig = ..., haptic_rate: typing.SupportsFloat | typing.SupportsIndex = 1000.0, control_rate: typing.SupportsFloat | typing.SupportsIndex = 200.0, transport_delay: typing.SupportsFloat | typing.SupportsIndex = 0.0, screws: typing.Any = None, device: typing.Any = None, device_to_proxy: typing.Any = ..., force_scale: typing.SupportsFloat | typing.SupportsIndex = 1.0, estimator: str = 'sg', arm: typing.Any = None, arm_q0: typing.Any = None, servo_model: ServoModel = ..., workspace: Workspace = ...) -> None:
        ...
    def configure(self, config: ControllerConfig) -> bool:
        """
        Run-time change; False (the old one kept) when refused.
        """
    def update(self, q: typing.Any = None, t_q: typing.SupportsFloat | typing.SupportsIndex = 0.0, F_T: typing.Any = None, q_arm: typing.Any = None) -> CycleOutput:
        """
        One tick: a joint sample q at t_q [s] (with a device), or the tool-frame wrench F_T; with an arm, its measured joints q_arm [rad].
        """
    @property
    def controller(self) -> ControllerConfig:
        ...
    @property
    def dt(self) -> float:
        ...
    @property
    def hold(self) -> bool:
        """
        HOLD: the command ramps to zero within the acceleration limits, the proxy holds.
        """
    @hold.setter
    def hold(self, arg1: bool) -> None:
        ...
    @property
    def pose(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def tick(self) -> int:
        ...
def ad(X: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
    """
    ad_X = [[w^, 0], [v^, w^]], eq. 4.
    """
def adjoint(g: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
    """
    Ad_g = [[R, 0], [p^ R, R]], eq. 4.
    """
def allowable_subspace(C: typing.Any, tol: typing.SupportsFloat | typing.SupportsIndex = 1e-09) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]"]:
    """
    Orthonormal rows spanning range(C): allowed twists.
    """
def body_wrench(g: typing.Any, F_world_at_tip: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    """
    (R^T m, R^T f).
    """
def build_info() -> dict[str, str]:
    """
    Versions of the core and the libraries it was built with.
    """
def compliance_change_frame(C: typing.Any, g: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
    """
    C^a = Ad_g C^b Ad_g^T for dX^a = Ad_g dX^b (eq. 18 as corrected in MATH.md).
    """
def compliance_from_screws(S: typing.Any, c: typing.Any = None, require_independent: bool = True) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
    """
    C = sum_i c_i S_i S_i^T (eq. 16) from screws S (m, 6) and compliances c (m,), default all 1.
    """
def constrained_subspace(C: typing.Any, tol: typing.SupportsFloat | typing.SupportsIndex = 1e-09) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]"]:
    """
    Orthonormal rows spanning null(C): wrenches that produce no twist.
    """
def dexp_inv(X: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
    """
    B_X of eq. 25: d/dt log(e) = B_X V_e for e' = e V_e.
    """
def dual_adjoint(g: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 6]"]:
    """
    Ad*_g = Ad_g^T (eq. 5 corrected).
    """
@typing.overload
def dvf_law(config: ControllerConfig, X_WT: typing.Any, X_WD: typing.Any, V_WD: typing.Any, screws: typing.Any, F_T: typing.Any) -> ControlTerms:
    """
    Eqs. 19 and 23 without limits; screws (m, 6) spatial, c_i = 1.
    """
@typing.overload
def dvf_law(config: ControllerConfig, g: typing.Any, g_d: typing.Any, V_d: typing.Any, screws: typing.Any, F_b: typing.Any) -> ControlTerms:
    """
    Deprecated keywords.
    """
def environment_kinds() -> dict:
    """
    {name: (environment_t kind code, number of parameters)}.
    """
def extrapolate(kind: str, t_env: typing.SupportsFloat | typing.SupportsIndex, params: typing.Any, dparams: typing.Any, ddparams: typing.Any, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    One environment state's parameters at t, by its second-order polynomial: p + dp h + ddp h^2 / 2, h = t - t_env (environment_t's layout per kind; a bad state is a ValueError). The daemon adds a third-order term from the state before (MeasuredEnvironment).
    """
def feedback_twist(law: str, k_p: typing.SupportsFloat | typing.SupportsIndex, k_r: typing.SupportsFloat | typing.SupportsIndex, g: typing.Any, g_d: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    """
    Body-frame feedback of Table 2 (k_w = k_p k_r, k_v = k_p).
    """
def hat(x: typing.Any) -> typing.Any:
    """
    Cross-product matrix of a 3-vector (3x3), or the 4x4 matrix [[psi^, q], [0, 0]] of a 6-vector (psi, q), eq. 1.
    """
def map_wrench_to_proxy(F_S: typing.Any, X_BS: typing.Any, X_WT: typing.Any, R_WB: typing.Any = ..., scale: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    """
    Stylus-frame wrench F_S (stylus pose X_BS in the device base B) to the proxy's tool frame T (pose X_WT); R_WB turns the base into the proxy's world (identity: parallel axes, as in the paper).
    """
def numerical_rank(M: typing.Any, tol: typing.SupportsFloat | typing.SupportsIndex = 1e-09) -> int:
    """
    Singular values above tol * the largest.
    """
def rotation_from_rpy(rpy: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    Rz(yaw) Ry(pitch) Rx(roll): the orientation of configuration files.
    """
def screw_intersection(A: typing.Any, B: typing.Any, tol: typing.SupportsFloat | typing.SupportsIndex = 1e-09) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]"]:
    """
    Orthonormal rows spanning span(A) & span(B): motions both primitives allow.
    """
def screw_rotation_about_line(s: typing.Any, r: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    """
    Table 1: S = (s, r x s).
    """
def screw_sum(A: typing.Any, B: typing.Any, tol: typing.SupportsFloat | typing.SupportsIndex = 1e-09) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]"]:
    """
    Orthonormal rows spanning span(A) + span(B), redundancy removed.
    """
def screws_fixed_configuration(g_d: typing.Any, g: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]"]:
    """
    Table 1: S = log(g_d^-1 g) as a unit screw (none at g_d).
    """
def screws_line(s: typing.Any, r: typing.Any, allow_roll: bool = True) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]"]:
    """
    Stay on a line: slide along s through r, optionally roll about it.
    """
def screws_plane(v1: typing.Any, v2: typing.Any, r: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]"]:
    """
    Table 1: (0, v1), (0, v2), (n, r x n) with n the plane's normal.
    """
def screws_remote_center(center: typing.Any, shaft: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]"]:
    """
    Remote centre of motion: pivot about three axes through center, insert along shaft.
    """
def screws_surface(g_d: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]"]:
    """
    The sphere set: (0, r_x), (0, r_y), (r_z, p_d x r_z).
    """
def screws_trajectory_tracking(V_d: typing.Any, g_d: typing.Any, g: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 6]"]:
    """
    Table 1: S1 = V_d, S2 = log(g_d^-1 g), unit, zero and parallel ones dropped.
    """
def se3_exp(X: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
    """
    exp of X = (psi, q) as a 4x4 pose, eqs. 7-8.
    """
def se3_inv(g: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
    """
    Inverse pose.
    """
def se3_log(g: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    """
    log of a 4x4 pose as (psi, q), eq. 10.
    """
def se3_norm(x: typing.Any) -> float:
    """
    ||g||_G of a 4x4 pose, or ||X|| = 1/2 sqrt(2 psi.psi + q.q) of a 6-vector, eq. 11.
    """
def simulate(environment: typing.Any, duration: typing.SupportsFloat | typing.SupportsIndex = 10.0, haptic_rate: typing.SupportsFloat | typing.SupportsIndex = 1000.0, control_rate: typing.SupportsFloat | typing.SupportsIndex = 200.0, transport_delay: typing.SupportsFloat | typing.SupportsIndex = 0.0, g0: typing.Any = ..., controller: ControllerConfig = ..., wrench: WrenchProfile = ..., screws: typing.Any = None, device: typing.Any = None, device_q0: typing.Any = None, quantization: typing.SupportsFloat | typing.SupportsIndex = 0.0001, noise: typing.SupportsFloat | typing.SupportsIndex = 0.0, seed: typing.SupportsInt | typing.SupportsIndex = 0, device_to_proxy: typing.Any = ..., force_scale: typing.SupportsFloat | typing.SupportsIndex = 1.0, environment_rate: typing.SupportsFloat | typing.SupportsIndex = 0.0, estimator: str = 'sg', arm: typing.Any = None, arm_q0: typing.Any = None, servo: ArmServo = ..., servo_model: typing.Any = None) -> typing.Any:
    """
    Closed-loop run on a Surface, a Curve or a fixed 4x4 pose (with `screws`); returns a dict of arrays, one row per haptic step. With `device` (a DeviceModel) the hand pushes a virtual device started at `device_q0`, and the controller sees the estimated wrench (F_T; the hand's true one is F_hand_T), mapped by the rotation `device_to_proxy` (identity: parallel axes, as in the paper) and `force_scale`. With `environment_rate` [Hz] > 0 the controller sees a closed-form surface only as states sampled at that rate and extrapolated between them, as the daemon does. With `arm` (an ArmModel) started at `arm_q0` the fixture acts on the arm's measured tool (g0 unused) and a simulated arm under `servo` executes its joint commands in lockstep; q_arm, qd_cmd and reflex are added. dft sees the servo through `servo_model` (a ServoModel; None: `servo`'s own figures, ServoModel(): a perfect servo).
    """
def so3_exp(psi: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    Rodrigues' formula, eq. 6.
    """
def so3_left_jacobian(psi: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    A(psi) of eq. 8.
    """
def so3_left_jacobian_inv(psi: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    A(psi)^-1.
    """
def so3_log(R: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
    """
    Rotation vector psi, |psi| in [0, pi] (eq. 9 corrected).
    """
def so3_project(M: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    Nearest rotation matrix (polar decomposition).
    """
def status_names(bits: typing.SupportsInt | typing.SupportsIndex) -> list[str]:
    """
    Names of the flags set in bits.
    """
def unit_screw(S: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    """
    Scaled to |psi| = 1, or |q| = 1 for a pure translation.
    """
def unit_screw_at(S: typing.Any, g: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    """
    Scaled so that the point of g moves at unit speed.
    """
def vee(M: typing.Any) -> typing.Any:
    """
    Inverse of hat: a 3x3 skew matrix to a 3-vector, a 4x4 se(3) matrix to 6.
    """
AUTH_REFUSALS: tuple = ('unsigned', 'bad tag', 'wrong role', 'stale', 'replayed')
AUTH_TRAILER: dict
CHANNELS: dict = {'joint_state': ('DVF_JOINT_STATE', 'device'), 'environment': ('DVF_ENVIRONMENT', 'environment'), 'config': ('DVF_CONFIG', 'console'), 'command': ('DVF_COMMAND', 'console'), 'proxy_state': ('DVF_PROXY_STATE', 'daemon'), 'status': ('DVF_STATUS', 'daemon'), 'arm_status': ('PANDA_STATUS', 'device'), 'arm_command': ('PANDA_COMMAND', 'daemon'), 'device_command': ('DVF_DEVICE_COMMAND', 'console'), 'observation': ('DVF_OBSERVATION', 'environment'), 'ecg': ('DVF_ECG', 'environment'), 'environment_truth': ('DVF_ENVIRONMENT_TRUTH', 'environment')}
CONFIDENCE: dict = {'warming_up': (1, 'not yet enough frames and beats for a forecast', True), 'frames_lost': (2, "no frame for longer than the tracker's frames_lost", True), 'outliers': (4, "the newest frames were all refused by the tracker's gate", True), 'ectopic': (8, "the beat in progress came premature: its shape is not the model's", False), 'no_ecg': (16, "no R-wave for longer than the tracker's ecg_lost", True)}
DAEMON_STREAMS: tuple = ('joint_state', 'environment', 'config', 'command', 'proxy_state', 'status', 'arm_status', 'arm_command')
ROLES: tuple = ('console', 'device', 'environment', 'daemon')
__version__: str = '0.1.0'
