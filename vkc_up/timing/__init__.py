"""Time parameterisation of joint paths with TOPPRA and Ruckig, limit verification and export.

Public API::

    from vkc_up.timing import build_limits, parameterize, verify, write_trajectory, TimedSegment
    limits = build_limits(chain.joint_names, urdf_joints, base_joints=chain.joint_names[:3],
                          defaults=LimitDefaults(acceleration=2.0, jerk=20.0))
    traj = parameterize(path, chain.joint_names, limits, method="toppra")  # 50 Hz (DEFAULT_RATE_HZ)
    traj.report.ok   # True: every returned trajectory has passed verify()
    segments = time_actions(action_results, limits, method="ruckig")  # a whole executed plan
    write_trajectory(out_dir, [TimedSegment("(pick-vkc ball_3 table_5 vkc)", traj, attached=())])
    replay(world, "vkc", [TimedSegment(...)]).ok   # PyBullet replay in a vkc_up.motion World

Modules: :mod:`.limits` (JointLimits, build_limits), :mod:`.path` (validation, densification, spline),
:mod:`.toppra_backend`, :mod:`.ruckig_backend`, :mod:`.verify`, :mod:`.export`, :mod:`.replay`,
:mod:`.plan` (time every action of an executed plan).
TOPPRA, Ruckig, SciPy and PyBullet are imported only when a trajectory is computed or replayed.
"""

from vkc_up.timing.export import TimedSegment, read_trajectory, write_trajectory
from vkc_up.timing.limits import BaseLimitSettings, JointLimits, LimitDefaults, build_limits
from vkc_up.timing.parameterize import METHODS, parameterize
from vkc_up.timing.path import GeometricPath, PathOptions, validate_waypoints
from vkc_up.timing.plan import time_actions
from vkc_up.timing.replay import Attachment, ReplayOptions, ReplayReport, grasp_error_hook, replay
from vkc_up.timing.ruckig_backend import RuckigOptions
from vkc_up.timing.toppra_backend import ToppraAttempt, ToppraOptions
from vkc_up.timing.trajectory import Trajectory
from vkc_up.timing.verify import VerificationOptions, VerificationReport, verify

__all__ = [
    "METHODS",
    "Attachment",
    "BaseLimitSettings",
    "GeometricPath",
    "JointLimits",
    "LimitDefaults",
    "PathOptions",
    "ReplayOptions",
    "ReplayReport",
    "RuckigOptions",
    "TimedSegment",
    "ToppraAttempt",
    "ToppraOptions",
    "Trajectory",
    "VerificationOptions",
    "VerificationReport",
    "build_limits",
    "grasp_error_hook",
    "parameterize",
    "read_trajectory",
    "replay",
    "time_actions",
    "validate_waypoints",
    "verify",
    "write_trajectory",
]
