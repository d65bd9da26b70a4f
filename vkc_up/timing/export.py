"""One trajectory file per plan: ``trajectory.json`` and ``trajectory.csv``.

A plan is a list of :class:`TimedSegment` (one per action: the action string, its trajectory and the
objects attached to the chain while it runs). The segments are laid end to end in time. Because the
virtual kinematic chain changes at every pick / place, segments may have different joint lists; the
files carry the union of joint names (in order of first appearance) and leave a joint's cells empty
(CSV) or absent (JSON, per-segment ``joint_names``) in segments that do not move it.

JSON (``format: "vkc_up.trajectory/1"``)::

    {"format", "joint_names", "duration_s", "metadata",
     "segments": [{"index", "action", "attached", "method", "rate_hz", "t_start", "t_end",
                   "joint_names", "t", "q", "qd", "qdd", ["qddd"], "verification"}]}

``t`` is global time (segment start + local time). CSV: one row per sample with columns ``time``,
``segment``, ``action``, ``attached`` (names joined by ``;``), then ``q:<joint>``, ``qd:<joint>``,
``qdd:<joint>`` (and ``qddd:<joint>`` when some segment is jerk-limited) for every joint in the
union. Consecutive segments share their boundary time (both rows are kept: the robot is at rest).

A robot's mimic joints (a gripper's second finger, a counter-rotating link) are not degrees of
freedom the planner or the time parameterisation sees; :func:`with_followers` adds their columns
(``multiplier * driver + offset``, derivatives scaled) so the files show every joint that moves.

Both files are written to temporary files in the output folder and renamed into place only after
both are complete, so a crash never leaves a half-written trajectory.
"""

from __future__ import annotations

import csv
import io
import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vkc_up.atomic_io import write_files_atomic
from vkc_up import input_files
from vkc_up.errors import TimingError
from vkc_up.timing.trajectory import Trajectory

FORMAT = "vkc_up.trajectory/1"


@dataclass
class TimedSegment:
    """One action's trajectory in a plan.

    Attributes:
        action: The plan action, e.g. ``"(pick-vkc ball_3 table_5 vkc)"``.
        trajectory: Its timed trajectory (a :class:`Trajectory`, or any object with ``joint_names``,
            ``t``, ``q``, ``qd``, ``qdd``, optional ``qddd``, ``method``, ``rate_hz``).
        attached: Names of the objects attached to the chain during this action.
    """

    action: str
    trajectory: Trajectory
    attached: Sequence[str] = field(default_factory=tuple)


@dataclass
class LoadedSegment:
    """A segment read back from ``trajectory.json`` (arrays, global time)."""

    index: int
    action: str
    attached: tuple[str, ...]
    method: str
    rate_hz: float
    joint_names: tuple[str, ...]
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    qddd: np.ndarray | None
    verification: dict | None


def with_followers(traj: Trajectory, followers: Mapping[str, tuple[str, float, float]]) -> Trajectory:
    """``traj`` with a column per follower ``{joint: (driver, multiplier, offset)}`` whose driver it has
    (position ``multiplier * q + offset``, velocity, acceleration and jerk ``multiplier *``)."""
    from dataclasses import replace

    names = list(traj.joint_names)
    add = [(n, names.index(d), m, c) for n, (d, m, c) in followers.items() if d in names and n not in names]
    if not add:
        return traj

    def extend(arr, with_offset: bool):
        if arr is None:
            return None
        arr = np.asarray(arr, float)
        cols = [m * arr[:, k] + (c if with_offset else 0.0) for _, k, m, c in add]
        return np.column_stack([arr, *cols])

    return replace(traj, joint_names=(*names, *(n for n, *_ in add)), q=extend(traj.q, True),
                   qd=extend(traj.qd, False), qdd=extend(traj.qdd, False), qddd=extend(traj.qddd, False))


def write_trajectory(
    out_dir: str | os.PathLike,
    segments: Sequence[TimedSegment],
    *,
    metadata: Mapping[str, Any] | None = None,
) -> tuple[Path, Path]:
    """Write ``trajectory.json`` and ``trajectory.csv`` for a plan into ``out_dir`` (created if needed).

    Args:
        out_dir: Output folder.
        segments: The plan's timed segments, in execution order.
        metadata: Extra JSON-serialisable information (task, planner, …) stored in the JSON file.

    Returns:
        (path of trajectory.json, path of trajectory.csv).

    Raises:
        TimingError: No segments, a segment with inconsistent array shapes or without an action label.
    """
    if not segments:
        raise TimingError("write_trajectory needs at least one segment")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    union: list[str] = []
    seg_docs = []
    t0 = 0.0
    for k, seg in enumerate(segments):
        doc = _segment_doc(k, seg, t0)
        for n in doc["joint_names"]:
            if n not in union:
                union.append(n)
        seg_docs.append(doc)
        t0 = doc["t_end"]
    doc = {
        "format": FORMAT,
        "joint_names": union,
        "duration_s": t0,
        "metadata": dict(metadata or {}),
        "segments": seg_docs,
    }
    try:
        json_text = json.dumps(doc, allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise TimingError(f"trajectory cannot be written as JSON: {exc}") from None
    paths = write_files_atomic(
        out, {"trajectory.json": json_text, "trajectory.csv": _csv_text(union, seg_docs)}, newline=""
    )
    return paths["trajectory.json"], paths["trajectory.csv"]


def _segment_doc(k: int, seg: TimedSegment, t0: float) -> dict:
    """The JSON document of segment ``k`` starting at global time ``t0``, its shapes checked."""
    traj = seg.trajectory
    if not isinstance(seg.action, str) or not seg.action:
        raise TimingError(f"segment {k} has no action label")
    names = list(traj.joint_names)
    t = np.asarray(traj.t, float)
    arrays = {"q": traj.q, "qd": traj.qd, "qdd": traj.qdd}
    if getattr(traj, "qddd", None) is not None:
        arrays["qddd"] = traj.qddd
    for key, arr in arrays.items():
        if np.shape(arr) != (len(t), len(names)):
            raise TimingError(
                f"segment {k} ({seg.action}): {key} has shape {np.shape(arr)},"
                f" expected {(len(t), len(names))}"
            )
    report = getattr(traj, "report", None)
    return {
        "index": k,
        "action": seg.action,
        "attached": list(seg.attached),
        "method": getattr(traj, "method", ""),
        "rate_hz": float(getattr(traj, "rate_hz", 0.0)),
        "t_start": t0,
        "t_end": t0 + float(t[-1]),
        "joint_names": names,
        "t": (t0 + t).tolist(),
        **{key: np.asarray(arr, float).tolist() for key, arr in arrays.items()},
        "verification": report.to_dict() if hasattr(report, "to_dict") else None,
    }


def _csv_text(union: Sequence[str], seg_docs: Sequence[dict]) -> str:
    """The CSV file: one row per sample, every joint of ``union`` in every row (empty where absent)."""
    header = ["time", "segment", "action", "attached"]
    kinds = ("q", "qd", "qdd") + (("qddd",) if any("qddd" in sd for sd in seg_docs) else ())
    for kind in kinds:
        header += [f"{kind}:{n}" for n in union]
    lines: list[list[str]] = [header]
    for sd in seg_docs:
        col = {n: i for i, n in enumerate(sd["joint_names"])}
        for r, tt in enumerate(sd["t"]):
            row = [repr(float(tt)), str(sd["index"]), sd["action"], ";".join(sd["attached"])]
            for kind in kinds:
                if kind not in sd:  # a segment without jerks (TOPPRA) in a file that has some
                    row += [""] * len(union)
                    continue
                vals = sd[kind][r]
                row += [repr(float(vals[col[n]])) if n in col else "" for n in union]
            lines.append(row)
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows(lines)
    return buf.getvalue()


def read_trajectory(path: str | os.PathLike) -> tuple[list[LoadedSegment], dict]:
    """Read ``trajectory.json`` (or the folder holding it) back.

    Returns:
        (segments, the whole JSON document).

    Raises:
        TimingError: Missing file, wrong format tag, malformed content.
    """
    p = Path(path)
    if p.is_dir():
        p = p / "trajectory.json"
    try:
        doc = json.loads(input_files.read_text(p, "trajectory", input_files.MAX_TRAJECTORY_BYTES, TimingError))
    except json.JSONDecodeError as exc:
        raise TimingError(f"{p}: cannot read trajectory: {exc}") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        tag = doc.get("format") if isinstance(doc, dict) else None
        raise TimingError(f"{p}: not a {FORMAT} file (format {tag!r})")
    out = []
    try:
        for sd in doc["segments"]:
            out.append(
                LoadedSegment(
                    index=int(sd["index"]),
                    action=sd["action"],
                    attached=tuple(sd["attached"]),
                    method=sd["method"],
                    rate_hz=float(sd["rate_hz"]),
                    joint_names=tuple(sd["joint_names"]),
                    t=np.array(sd["t"], float),
                    q=np.array(sd["q"], float),
                    qd=np.array(sd["qd"], float),
                    qdd=np.array(sd["qdd"], float),
                    qddd=np.array(sd["qddd"], float) if "qddd" in sd else None,
                    verification=sd.get("verification"),
                )
            )
    except (KeyError, TypeError, ValueError) as exc:
        raise TimingError(f"{p}: malformed trajectory segment: {exc}") from None
    return out, doc
