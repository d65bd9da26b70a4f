"""Children started by :func:`vkc_up.child_processes.spawn`: own group, parent-death signal, memory limit."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time

from vkc_up import child_processes


def test_a_child_runs_in_its_own_group_and_end_kills_the_group():
    proc = child_processes.spawn([sys.executable, "-c", "import subprocess, sys; "
                                  "subprocess.Popen(['sleep', '60']); sys.stdout.write('up\\n'); "
                                  "sys.stdout.flush(); import time; time.sleep(60)"],
                                 stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline() == "up\n"
    assert os.getpgid(proc.pid) == proc.pid != os.getpgid(0)
    grandchildren = [int(p) for p in os.listdir("/proc") if p.isdigit() and _parent(int(p)) == proc.pid]
    assert grandchildren
    child_processes.end(proc)
    assert proc.returncode is not None
    time.sleep(0.2)
    assert all(_parent(p) is None or _state(p) == "Z" for p in grandchildren)


def test_the_child_dies_with_its_parent(tmp_path):
    """A parent killed outright (no cleanup of its own runs) takes its child with it."""
    script = textwrap.dedent("""
        import sys, time
        from vkc_up import child_processes
        p = child_processes.spawn(["sleep", "60"])
        print(p.pid, flush=True)
        time.sleep(60)
    """)
    parent = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    child = int(parent.stdout.readline())
    assert _parent(child) == parent.pid
    parent.kill()
    parent.wait()
    end = time.monotonic() + 2.0
    while _alive(child) and time.monotonic() < end:
        time.sleep(0.02)
    assert not _alive(child)


def test_the_memory_limit_applies_and_a_smaller_one_of_the_parent_is_kept():
    code = "import resource; print(resource.getrlimit(resource.RLIMIT_AS)[0] >> 20)"
    proc = child_processes.spawn([sys.executable, "-c", code], memory_limit_mb=3000, stdout=subprocess.PIPE)
    assert int(proc.communicate()[0]) == 3000
    # a parent under ``ulimit -v 2 GiB`` asking for 4 GiB: the child gets the 2 GiB, not a start-up error
    script = textwrap.dedent(f"""
        import resource, subprocess
        resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))
        from vkc_up import child_processes
        p = child_processes.spawn(["python3", "-c", {code!r}], memory_limit_mb=4096, stdout=subprocess.PIPE)
        print(p.communicate()[0].decode().strip())
    """)
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True).stdout
    assert int(out) == 2048


def _parent(pid: int) -> int | None:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return int(fh.read().rsplit(")", 1)[1].split()[1])
    except OSError:
        return None


def _state(pid: int) -> str | None:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0]
    except OSError:
        return None


def _alive(pid: int) -> bool:
    return _state(pid) not in (None, "Z")
