"""SIGINT, SIGTERM and SIGHUP end a run through its cleanup with one exit status (:mod:`vkc_up.termination`).

Regressions of the signals fuzz family (issue 24): each test puts the signal at the moment a failure
was found, deterministically (the process signals itself there), in a real process with a private
``TMPDIR`` so that "no temporary file left" is exact.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap

import pytest
from cli_process import default_signal_actions, processes_of

SIGNALS = [signal.SIGINT, signal.SIGTERM, signal.SIGHUP]


def _status(sig: int) -> int:
    return 130 if sig == signal.SIGINT else 128 + sig


def _run(tmp_path, args: list[str]) -> subprocess.CompletedProcess:
    """``python ARGS`` in ``tmp_path`` with a private TMPDIR and SIGINT's and SIGHUP's default actions
    (a background job of a shell would inherit SIGINT ignored, one under ``nohup`` SIGHUP)."""
    tmpdir = tmp_path / "tmp"
    tmpdir.mkdir()
    env = dict(os.environ, TMPDIR=str(tmpdir))
    done = subprocess.run([sys.executable, *args], cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=120, preexec_fn=default_signal_actions)
    assert processes_of(tmpdir) == {}, "processes of the run left"
    done.temp_left = sorted(p.name for p in tmpdir.iterdir())  # type: ignore[attr-defined]
    return done


def _run_interrupted(tmp_path, setup: str, block: str) -> subprocess.CompletedProcess:
    """Run a script doing ``setup`` then ``block`` under :func:`termination_raises`, exiting with the
    status the CLI's main gives an interruption (130, 128 + N)."""
    (tmp_path / "run.py").write_text(textwrap.dedent(setup) + textwrap.dedent("""
        import sys
        from vkc_up.termination import Terminated, termination_raises
        try:
            with termination_raises():
        """) + textwrap.indent(textwrap.dedent(block), " " * 8) + textwrap.dedent("""
        except Terminated as stop:
            sys.exit(128 + stop.signal_number)
        except KeyboardInterrupt:
            sys.exit(130)
        """))
    return _run(tmp_path, ["run.py"])


#: what a library does with an exception raised within its import: trimesh's optional imports swallow
#: it (the run went on as if no signal came); numpy's C ``import_array`` (run by ``import pybullet``)
#: turns it into ``ImportError: numpy._core.multiarray failed to import`` (a traceback)
LIBRARY_HANDLING = {"swallowed": "pass", "converted": "raise ImportError('numpy._core.multiarray failed to import')",
                    "propagated": "raise"}


@pytest.mark.parametrize("handling", sorted(LIBRARY_HANDLING))
@pytest.mark.parametrize("sig", SIGNALS)
def test_a_signal_during_a_library_import_ends_the_run_after_it(tmp_path, sig, handling):
    """A signal arriving while a module imports is acted on when the import is done, not inside it (an
    exception raised in the middle of an import can also break importlib's module locks)."""
    (tmp_path / "library.py").write_text(textwrap.dedent(f"""
        try:
            import os, time
            os.kill(os.getpid(), {int(sig)})
            time.sleep(0.2)
        except BaseException:
            {LIBRARY_HANDLING[handling]}
        open("imported whole", "w").close()
    """))
    done = _run_interrupted(tmp_path, "", """
        import library
        print("the run went on")
    """)
    assert (done.returncode, done.stdout) == (_status(sig), "")
    assert (tmp_path / "imported whole").exists()


@pytest.mark.parametrize("sig", SIGNALS)
def test_a_signal_inside_a_finaliser_is_not_lost(tmp_path, sig):
    """An exception raised in a ``__del__`` (or importlib's weak-reference callback of a module lock, as
    the fuzz run found) is printed as "Exception ignored" and lost: the run went on."""
    done = _run_interrupted(tmp_path, f"""
        import os, time

        class Finalised:
            def __del__(self):  # the signal arrives while a finaliser runs
                os.kill(os.getpid(), {int(sig)})
                time.sleep(0.1)
    """, """
        Finalised()
        time.sleep(2)
        print("the run went on")
    """)
    assert (done.returncode, done.stdout) == (_status(sig), "")
    assert "Exception ignored" not in done.stderr


@pytest.mark.parametrize("sig", SIGNALS)
def test_a_signal_during_the_exit_cleanup_lets_it_finish(tmp_path, sig):
    """After the command, the default actions came back: a signal during the exit cleanup killed the
    process (exit -N) before the LAPKT worker's folder was removed."""
    (tmp_path / "run.py").write_text(textwrap.dedent(f"""
        import atexit, os, sys
        import vkc_up.planners.lapkt_isolation  # its exit cleanup first: it runs after the signal below
        atexit.register(os.kill, os.getpid(), {int(sig)})
        from vkc_up.cli import entry
        entry()
    """))
    done = _run(tmp_path, ["run.py", "plan", "--task", "drawer", "--planner", "iws"])  # iws: in the worker
    assert done.returncode == 0, done.stderr[-2000:]
    assert "Traceback" not in done.stderr
    assert done.temp_left == []


def test_a_ctrl_c_through_code_run_from_a_string_exits_130_under_python_m(tmp_path):
    """CPython notes a Ctrl-C leaving code run from a string (SciPy's import shim runs one) as
    unhandled even when caught later, and ``python -m`` then ended itself by SIGINT (-2) at exit
    after main had printed "interrupted" and returned 130."""
    (tmp_path / "run.py").write_text(textwrap.dedent("""
        from vkc_up import cli

        real_build_parser = cli.build_parser

        def build_parser_interrupted(argv=None):  # a Ctrl-C arriving in code run from a string
            exec("import os, signal, time; os.kill(os.getpid(), signal.SIGINT); time.sleep(1)")
            return real_build_parser(argv)

        cli.build_parser = build_parser_interrupted
        cli.entry()
    """))
    done = _run(tmp_path, ["-m", "run", "plan", "--task", "drawer"])
    assert (done.returncode, done.stderr) == (130, "vkc-up: interrupted\n")


def test_a_signal_while_the_lapkt_worker_starts_leaves_no_folder(tmp_path):
    """A signal between the worker's temporary folder being made and the worker being recorded for
    the exit cleanup left the folder."""
    (tmp_path / "run.py").write_text(textwrap.dedent("""
        import os, signal, sys
        from vkc_up import child_processes
        from vkc_up.termination import Terminated, termination_raises

        real_spawn = child_processes.spawn

        def spawn_signalled(*args, **kwargs):  # the signal arrives while the worker starts
            os.kill(os.getpid(), signal.SIGTERM)
            return real_spawn(*args, **kwargs)

        child_processes.spawn = spawn_signalled
        from vkc_up.planners.lapkt_isolation import LapktWorker
        try:
            with termination_raises():
                LapktWorker()
                print("the run went on")
        except Terminated:
            sys.exit(143)
    """))
    done = _run(tmp_path, ["run.py"])
    assert (done.returncode, done.stdout) == (143, "")
    assert done.temp_left == []


@pytest.mark.parametrize("sig", SIGNALS)
def test_a_signal_while_a_motion_session_closes_still_removes_its_folder(tmp_path, sig):
    """A short run can end just as a signal comes: one arriving while the session's PyBullet world
    closes is acted on after its temporary folder is removed, not in between (found by CI: the demo's
    ``vkc_motion_`` folder left behind)."""
    done = _run_interrupted(tmp_path, f"""
        import os
        from vkc_up.motion.session import MotionSession
        from vkc_up.motion.world import World
        from vkc_up.scene.generators import drawer

        real_close = World.close

        def close_signalled(self):  # once: the world closes again at exit, outside the handlers
            World.close = real_close
            os.kill(os.getpid(), {int(sig)})
            real_close(self)

        World.close = close_signalled
        """, """
        session = MotionSession(drawer())
        session.close()
        print("the run went on")
        """)
    assert (done.returncode, done.stdout) == (_status(sig), "")
    assert done.temp_left == []
