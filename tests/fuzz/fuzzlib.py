"""The fuzz suite's harness: run ``vkc-up`` in-process on one input and check the invariants.

Shared by the fuzz tests (``tests/fuzz/test_fuzz_*.py``) and the long profile (``benchmarks/fuzz.py``).
An input is run by :func:`run_cli` in a fresh working folder, with :mod:`tempfile` (and ``TMPDIR`` for
planner subprocesses) pointed at a private folder, so that "no temporary file left" and "nothing
written outside ``--out``" can be checked exactly even while other processes use ``/tmp``.

The invariants (:func:`check_invariants`), on every example:

* the exit status is 0, 1 or 2, and 2 when the input is known to be bad;
* no traceback on stderr, and stderr at most :data:`MAX_STDERR_BYTES`;
* nothing written in the working folder outside ``--out``; nothing left in ``--out`` on exit 2;
* no temporary file or folder left;
* with ``--timeout T``, the call returns within ``T + TIMEOUT_SLACK_S``.

And what the example's label says it must give (:func:`check_expectation`): its exit status, and for
``plan`` / ``solve`` with ``--json`` a result object whose ``status`` agrees with the exit status (0
``solved``, 1 any other) and is one the example allows. A ``timeout`` status is always allowed when
the call had ``--timeout``: the wall clock only caps a run.

:attr:`Outcome.stage` says how far an input got: ``refused`` (exit 2), ``planner`` (a ``plan`` /
``solve`` result came back: the input was read and a planner ran), ``output`` (another command
succeeded) or ``failed`` (exit 1 without a planner result).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import shutil
import tempfile
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from vkc_up.cli import main

REPO = Path(__file__).resolve().parents[2]
PDDL_DIR = REPO / "pddl"
URDF_DIR = REPO / "urdf"
MAX_STDERR_BYTES = 2048
TIMEOUT_SLACK_S = 2.0
EXIT_CODES = (0, 1, 2)
#: the ``status`` values of a ``plan`` / ``solve`` result (README, "Statuses")
PLAN_STATUSES = ("solved", "unsolvable", "not_found", "timeout", "error")
PLANNING_COMMANDS = ("plan", "solve")


@dataclass
class Outcome:
    """What one ``vkc-up`` call did."""

    argv: list[str]
    code: int
    stdout: str
    stderr: str
    elapsed_s: float
    written_outside: list[str] = field(default_factory=list)
    left_in_out: list[str] = field(default_factory=list)
    temp_left: list[str] = field(default_factory=list)

    @property
    def command(self) -> str:
        return self.argv[0] if self.argv else ""

    def result(self) -> dict | None:
        """The JSON object the command printed on stdout, or None."""
        try:
            data = json.loads(self.stdout)
        except ValueError:
            return None
        return data if isinstance(data, dict) else None

    @property
    def stage(self) -> str:
        """How far the input got (see the module docstring)."""
        if self.code == 2:
            return "refused"
        data = self.result()
        if self.command in PLANNING_COMMANDS and data is not None and data.get("status") in PLAN_STATUSES:
            return "planner"
        return "output" if self.code == 0 else "failed"


def _tree(root: Path) -> dict[str, tuple[int, int]]:
    """``{relative path: (size, mtime_ns)}`` of every file and folder under ``root``."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            try:
                st = p.lstat()
            except FileNotFoundError:
                continue
            out[str(p.relative_to(root))] = (st.st_size, st.st_mtime_ns)
    return out


def _exists(p: Path) -> bool:
    try:
        return p.exists()
    except OSError:  # a name too long for the file system
        return False


def _is_dir(p: Path) -> bool:
    try:
        return p.is_dir()
    except OSError:
        return False


def _within(rel: str, out: str) -> bool:
    """Whether ``rel`` is the output ``out``, inside it, or a folder made to hold it."""
    out = os.path.normpath(out)
    return rel == out or rel.startswith(out + "/") or out.startswith(rel + "/")


class Sandbox:
    """A working folder plus a private temporary folder, reused across examples (emptied each time)."""

    def __init__(self, root: str | os.PathLike | None = None) -> None:
        warm_up_lapkt()
        self.root = Path(tempfile.mkdtemp(prefix="vkc_fuzz_", dir=root))
        self.work = self.root / "work"
        self.tmp = self.root / "tmp"
        self.work.mkdir()
        self.tmp.mkdir()

    def reset(self) -> Path:
        for p in (self.work, self.tmp):
            shutil.rmtree(p, ignore_errors=True)
            p.mkdir()
        return self.work

    def close(self) -> None:
        shutil.rmtree(self.root, ignore_errors=True)

    @contextlib.contextmanager
    def private_tempdir(self):
        saved_dir, saved_env = tempfile.tempdir, os.environ.get("TMPDIR")
        tempfile.tempdir = str(self.tmp)
        os.environ["TMPDIR"] = str(self.tmp)
        try:
            yield
        finally:
            tempfile.tempdir = saved_dir
            if saved_env is None:
                os.environ.pop("TMPDIR", None)
            else:
                os.environ["TMPDIR"] = saved_env

    def run(self, argv: list[str], out: str | list[str] | None = None) -> Outcome:
        """Run ``vkc-up ARGV`` in-process from the working folder.

        Args:
            argv: the arguments.
            out: the output path(s) the command may write (``--out``, and ``--map`` for ``chain``),
                relative to the working folder; None if it writes nothing.
        """
        outs = [] if out is None else [out] if isinstance(out, str) else list(out)
        before = _tree(self.work)
        existed = {o: _exists(self.work / o) for o in outs}
        out_before = {o: _tree(self.work / o) if _is_dir(self.work / o) else {} for o in outs}
        stdout, stderr = io.StringIO(), io.StringIO()
        cwd = os.getcwd()
        start = time.perf_counter()
        try:
            os.chdir(self.work)
            with self.private_tempdir(), contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
                try:
                    code = main(list(argv))
                except SystemExit as exc:  # argparse
                    code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
                except Exception:  # what the real command would print before exiting 1
                    traceback.print_exc()
                    code = 1
        finally:
            os.chdir(cwd)
        elapsed = time.perf_counter() - start
        after = _tree(self.work)
        outside = [rel for rel, stamp in after.items()
                   if before.get(rel) != stamp and not any(_within(rel, o) for o in outs)]
        left = []
        if code == 2:
            for o in outs:
                p = self.work / o
                if not _exists(p):
                    continue
                now = _tree(p) if _is_dir(p) else {}
                changed = sorted(f"{o}/{k}" for k, v in now.items() if out_before[o].get(k) != v)
                if not existed[o]:
                    changed = changed or [o]
                elif p.is_file() and before.get(o) != after.get(o):
                    changed.append(o)
                left += changed
        return Outcome(list(argv), code, stdout.getvalue(), stderr.getvalue(), elapsed, sorted(outside), left,
                       self._temp_left())

    def _temp_left(self) -> list[str]:
        """Entries left in the private temporary folder. A persistent LAPKT worker started during the
        call keeps its folder while it lives, so the pool is closed (which removes them) before the
        folder is judged, and a worker is started again outside the sandbox for the next example."""
        if not os.listdir(self.tmp):
            return []
        from vkc_up.planners.lapkt_isolation import POOL

        POOL.close_all()
        left = sorted(os.listdir(self.tmp))
        warm_up_lapkt()
        return left


def warm_up_lapkt() -> None:
    """Leave one idle LAPKT worker in the pool, its folder in the normal temporary folder, so that the
    examples reuse it rather than start workers inside the sandbox."""
    from vkc_up.domains import build_problem
    from vkc_up.scene.generators import drawer
    from vkc_up.planners import solve

    solve(build_problem(drawer(), "vkc"), "bfws", timeout_s=60)


def check_invariants(o: Outcome, *, bad: bool = False, timeout_s: float | None = None) -> None:
    """Assert the invariants of the module docstring on one outcome.

    Args:
        o: the outcome.
        bad: the input is known to be bad, so the status must be 2.
        timeout_s: the ``--timeout`` given, if any.
    """
    what = f"vkc-up {' '.join(a[:60] for a in o.argv)[:400]}"
    assert o.code in EXIT_CODES, f"{what}: exit {o.code}\n{o.stderr[-2000:]}"
    if bad:
        assert o.code == 2, f"{what}: bad input gave exit {o.code}\n{o.stderr[-1000:]}"
    assert "Traceback" not in o.stderr, f"{what}: traceback\n{o.stderr[-3000:]}"
    assert len(o.stderr.encode()) <= MAX_STDERR_BYTES, f"{what}: {len(o.stderr.encode())} bytes of stderr"
    assert not o.written_outside, f"{what}: wrote outside --out: {o.written_outside[:5]}"
    assert not o.left_in_out, f"{what}: exit 2 left {o.left_in_out[:5]} in --out"
    assert not o.temp_left, f"{what}: left temporary files {o.temp_left[:5]}"
    if timeout_s is not None:
        assert o.elapsed_s <= timeout_s + TIMEOUT_SLACK_S, f"{what}: {o.elapsed_s:.1f} s for --timeout {timeout_s}"


def check_expectation(o: Outcome, expect: tuple[int, ...] | None = None,
                      statuses: tuple[str, ...] | None = None) -> None:
    """Assert the exit status is one of ``expect`` and, for ``plan`` / ``solve --json``, that the
    printed result's status agrees with the exit status and is one of ``statuses`` (see the module
    docstring; ``timeout`` passes when the call had ``--timeout``)."""
    what = f"vkc-up {' '.join(a[:60] for a in o.argv)[:400]}"
    data = o.result()
    status = data.get("status") if data is not None else None
    timed = "--timeout" in o.argv
    if o.command in PLANNING_COMMANDS and "--json" in o.argv and o.code in (0, 1) and "--help" not in o.argv:
        assert status in PLAN_STATUSES, f"{what}: exit {o.code} without a JSON result\n{o.stdout[:500]}"
        assert (o.code == 0) == (status == "solved"), f"{what}: exit {o.code} with status {status}"
    if timed and status == "timeout":
        return
    if expect is not None:
        assert o.code in expect, (f"{what}: exit {o.code} (status {status}), expected {expect}\n"
                                  f"{o.stderr[-1000:]}{(data or {}).get('message', '')}")
    if statuses is not None and status is not None:
        assert status in statuses, f"{what}: status {status}, expected {statuses}: {data.get('message')}"
