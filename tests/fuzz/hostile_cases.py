"""The fuzz families of issue 24: special files, huge inputs under a memory cap, signals at random
times, concurrent runs into one folder. Each family is a Hypothesis strategy of cases and a ``run``
that checks the family's invariants on one case (an ``AssertionError`` names the broken one).

Shared by ``tests/fuzz/test_fuzz_hostile.py`` (the fixed, small CI profile) and
``benchmarks/fuzz_hostile.py`` (the long profile). The common invariants come from
:func:`fuzzlib.check_invariants` (exit status, no traceback, short stderr, nothing written outside
``--out``, no temporary file left); the families add:

* special files / huge inputs: exit 2 with one error line, within a few seconds, naming what is
  wrong (the kind of file, the cap), under an address-space cap a little above what the process
  already uses (an input read whole, or a structure built of it, would raise ``MemoryError``);
* signals: no process of the run left (orphans included), no temporary file left, no traceback, an
  exit status saying how the run ended, and the output folder holding one whole run (the previous
  one or the new one), no staging folder;
* concurrent runs: after two processes committed runs into one folder (one of them signalled at a
  random moment), the folder holds exactly one run's files, all of them, and no staging folder.
"""

from __future__ import annotations

import contextlib
import json
import os
import resource
import signal
import socket
import time
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from hypothesis import strategies as st

from fuzzlib import PDDL_DIR, URDF_DIR, Sandbox, check_invariants

DOMAIN = str(PDDL_DIR / "vkc" / "drawer" / "domain.pddl")
PROBLEM = str(PDDL_DIR / "vkc" / "drawer" / "problem.pddl")
#: how long a refusal of a special or huge file may take, s (it reads nothing)
REFUSAL_S = 5.0
#: the address space an example may add to the process, bytes
MEMORY_HEADROOM = 256 << 20


@dataclass
class FileCase:
    """A special or huge file in one input role (a special file is reached through ``hops`` symbolic
    links from a folder ``depth`` levels down, named by an absolute path or not)."""

    family: str
    role: str
    kind: str
    size: int = 0
    hops: int = 0
    depth: int = 0
    absolute: bool = False
    argv: list[str] = field(default_factory=list)
    out: str | list[str] | None = None


# -------------------------------------------------------------------------------------- roles
ROLES = ("task", "robot", "domain", "problem", "urdf", "mesh", "srdf")


def _argv_for(role: str, name: str) -> tuple[list[str], str | list[str] | None]:
    """The command reading ``name`` (in the working folder) in ``role``, and its outputs."""
    chain_out = ["v.urdf", "v.json"]
    if role == "task":
        return ["plan", "--task", name, "--timeout", "5"], None
    if role == "robot":
        return ["robot", "check", name], None
    if role == "domain":
        return ["solve", name, PROBLEM, "--timeout", "5"], None
    if role == "problem":
        return ["solve", DOMAIN, name, "--timeout", "5"], None
    if role == "urdf":
        return ["chain", "--robot", name, "--ee", "x", "--out", "v.urdf"], chain_out
    if role == "mesh":  # a URDF whose collision mesh is the file
        return ["chain", "--robot", "m.urdf", "--ee", "x", "--out", "v.urdf"], chain_out
    return ["robot", "check", "r.yaml"], None  # srdf: a robot file naming it


def _wrap(box: Sandbox, role: str, name: str) -> None:
    """The files that point at ``name`` for the mesh and SRDF roles."""
    if role == "mesh":
        text = (URDF_DIR / "drawer.urdf").read_text()
        start = text.index("<collision>")
        g0, g1 = text.index("<geometry>", start), text.index("</geometry>", start)
        text = text[:g0] + f'<geometry><mesh filename="{name}"/>' + text[g1:]
        (box.work / "m.urdf").write_text(text)
    elif role == "srdf":
        (box.work / "r.yaml").write_text(yaml.safe_dump({
            "urdf": "vkc_up:husky_ur5e", "srdf": name, "group": ["ur_arm_shoulder_pan_joint"],
            "ee_link": "ur_arm_ee_link"}))


# ------------------------------------------------------------------------------- special files
SPECIAL_KINDS = ("fifo", "dev_zero", "dev_urandom", "dev_null", "folder", "socket", "dangling")
_KIND_WORDS = {"fifo": "FIFO", "dev_zero": "device", "dev_urandom": "device", "dev_null": "device",
               "folder": "folder", "socket": "socket", "dangling": ""}


def _make_special(box: Sandbox, case: FileCase, name: str) -> contextlib.AbstractContextManager:
    """The special file of ``case``, reached from ``name`` through its chain of links."""
    kind = case.kind
    folder = box.work.joinpath(*[f"d{i}" for i in range(case.depth)])
    folder.mkdir(parents=True, exist_ok=True)
    link = box.work / name
    path = link if case.hops == 0 and case.depth == 0 else folder / f"real_{name}"
    for hop in range(case.hops):
        target = folder / f"hop{hop}_{name}"
        os.symlink(target if case.absolute else os.path.relpath(target, link.parent), link)
        link = target
    if link != path:
        os.symlink(path if case.absolute else os.path.relpath(path, link.parent), link)
    if kind == "fifo":
        os.mkfifo(path)
    elif kind.startswith("dev_"):
        os.symlink(f"/dev/{kind[4:]}", path)
    elif kind == "folder":
        path.mkdir()
    elif kind == "dangling":
        os.symlink(box.work / "nowhere" / name, path)
    elif kind == "socket":
        sock = socket.socket(socket.AF_UNIX)
        sock.bind(str(path))
        return contextlib.closing(sock)
    return contextlib.nullcontext()


@st.composite
def special_case(draw) -> FileCase:
    role, kind = draw(st.sampled_from(ROLES)), draw(st.sampled_from(SPECIAL_KINDS))
    return FileCase("special", role, kind, hops=draw(st.integers(0, 6)), depth=draw(st.integers(0, 4)),
                    absolute=draw(st.booleans()))


# --------------------------------------------------------------------------------- huge inputs
@st.composite
def huge_case(draw) -> FileCase:
    """A sparse file past its role's cap (up to 8 GB: it costs no disk), or a count past a cap."""
    from vkc_up import input_files as caps

    cap = {"task": caps.MAX_TASK_BYTES, "robot": caps.MAX_ROBOT_FILE_BYTES, "domain": caps.MAX_PDDL_BYTES,
           "problem": caps.MAX_PDDL_BYTES, "urdf": caps.MAX_URDF_BYTES, "mesh": caps.MAX_MESH_BYTES,
           "srdf": caps.MAX_SRDF_BYTES}
    kind = draw(st.sampled_from(("sparse", "sparse", "links", "samples", "obstacles")))
    if kind == "sparse":
        role = draw(st.sampled_from(ROLES))
        return FileCase("huge", role, kind, draw(st.integers(cap[role] + 1, 8 << 30)))
    if kind == "links":
        return FileCase("huge", "urdf", kind, draw(st.integers(130, 20_000)))
    if kind == "samples":
        return FileCase("huge", "robot", kind, draw(st.integers(200_001, 10**15)))
    from vkc_up.scene.spec import MAX_OBSTACLES

    return FileCase("huge", "task", kind, draw(st.integers(MAX_OBSTACLES + 1, 2 * MAX_OBSTACLES + 500)))


def _make_huge(box: Sandbox, case: FileCase, name: str) -> list[str]:
    """Write the case's input; returns the command line."""
    if case.kind == "sparse":
        with open(box.work / name, "wb") as fh:
            fh.truncate(case.size)
        return _argv_for(case.role, name)[0]
    if case.kind == "links":
        links = "".join(f'<link name="l{i}"/>' for i in range(case.size))
        joints = "".join(f'<joint name="j{i}" type="fixed"><parent link="l{i}"/><child link="l{i + 1}"/></joint>'
                         for i in range(case.size - 1))
        (box.work / name).write_text(f'<robot name="r">{links}{joints}</robot>')
        return _argv_for("urdf", name)[0]
    if case.kind == "samples":
        return ["robot", "check", "husky_ur5e", "--samples", str(case.size)]
    from vkc_up.scene.generators import drawer

    d = drawer().to_dict()
    d["obstacles"] = [dict(d["obstacles"][0], name=f"ob{i}") for i in range(case.size)]
    (box.work / name).write_text(yaml.safe_dump(d))
    return ["plan", "--task", name, "--timeout", "5"]


@contextlib.contextmanager
def memory_capped(headroom: int = MEMORY_HEADROOM):
    """Lower this process's soft address-space limit to what it uses now plus ``headroom``."""
    with open("/proc/self/statm") as fh:
        used = int(fh.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    cap = used + headroom if hard == resource.RLIM_INFINITY else min(used + headroom, hard)
    resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


_EXTENSIONS = {"task": "yaml", "robot": "yaml", "domain": "pddl", "problem": "pddl", "urdf": "urdf",
               "mesh": "stl", "srdf": "srdf"}


def run_file_case(box: Sandbox, case: FileCase):
    """Run a special-file or huge-input case and check its invariants."""
    work = box.reset()
    name = f"input.{_EXTENSIONS[case.role]}"
    _wrap(box, case.role, name)
    argv, out = _argv_for(case.role, name)
    keep = contextlib.nullcontext()
    if case.family == "special":
        keep = _make_special(box, case, name)
    else:
        argv = _make_huge(box, case, name)
    case.argv, case.out = argv, out
    with keep:
        if case.family == "huge":
            with memory_capped():
                o = box.run(argv, out=out)
        else:
            o = box.run(argv, out=out)
    check_invariants(o, bad=True)
    errors = [ln for ln in o.stderr.strip().splitlines() if not ln.startswith(("usage:", " "))]
    assert len(errors) == 1, f"{argv}: not one error line: {o.stderr[-1000:]}"
    assert o.elapsed_s < REFUSAL_S + (3.0 if case.kind == "obstacles" else 0.0), \
        f"{argv}: {o.elapsed_s:.1f} s to refuse"
    word = _KIND_WORDS.get(case.kind, "") if case.family == "special" else ""
    if case.family == "huge" and case.kind != "obstacles":
        word = "cap"
    assert word in errors[0], f"{argv}: the error does not say {word!r}: {errors[0]}"
    assert not work.joinpath("v.urdf").exists()
    return o


# -------------------------------------------------------------------------- signals, real runs
SIGNAL_COMMANDS = {
    "fd": ["plan", "--task", "rearrange", "--objects", "30", "--planner", "fd:astar-blind", "--timeout", "60"],
    "iws": ["plan", "--task", "rearrange", "--objects", "60", "--planner", "iws", "--timeout", "60"],
    "bfws": ["plan", "--task", "rearrange", "--objects", "8", "--planner", "bfws"],
    "demo": ["demo", "--task", "drawer", "--no-render", "--out", "out"],
}


@dataclass
class SignalCase:
    command: str
    signal_number: int
    delay_s: float
    argv: list[str] = field(default_factory=list)


@st.composite
def signal_case(draw) -> SignalCase:
    """A run signalled at a random moment after ``vkc-up`` has installed its handlers (before that,
    Python's own start-up gives the signal its default action), up to well into the search or the
    writing of outputs."""
    command = draw(st.sampled_from(sorted(SIGNAL_COMMANDS)))
    sig = draw(st.sampled_from([signal.SIGTERM, signal.SIGINT, signal.SIGHUP]))
    return SignalCase(command, int(sig), draw(st.floats(0.0, 5.0)))


def _demo_outputs(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())} if folder.is_dir() else {}


def _check_one_run(folder: Path, before: dict[str, bytes]) -> None:
    """``folder`` holds ``before`` unchanged, or one whole run: its summary lists exactly its files."""
    after = _demo_outputs(folder)
    assert not any(n.startswith(".vkc-run-") for n in after), f"staging folder left: {sorted(after)}"
    if after == before:
        return
    summary = json.loads(after["summary.json"])
    listed = {Path(p).name for p in summary["outputs"].values()}
    assert listed == set(after), f"a mixed folder: {sorted(after)} vs the summary's {sorted(listed)}"


def run_signal_case(box: Sandbox, case: SignalCase) -> None:
    """Start the run as a real process, signal it after ``delay_s``, check what it left."""
    from cli_process import kill_all, processes_of, start, temp_left, wait_for_handlers, wait_gone

    work = box.reset()
    tmpdir = box.root / f"sigtmp-{time.monotonic_ns()}"
    case.argv = list(SIGNAL_COMMANDS[case.command])
    before: dict[str, bytes] = {}
    if case.command == "demo":  # a finished run in the folder first: the new one must not mix with it
        seed_out = work / "out"
        seed_out.mkdir()
        (seed_out / "plan.json").write_text("{}")
        (seed_out / "summary.json").write_text(json.dumps({"outputs": {"plan": str(seed_out / "plan.json"),
                                                                       "summary": "summary.json"}}))
        before = _demo_outputs(seed_out)
        case.argv += ["--seed", "1"]
    proc = start(case.argv, tmpdir, work, stdout=None)
    try:
        wait_for_handlers(proc)
        time.sleep(case.delay_s)
        if proc.poll() is None:
            proc.send_signal(case.signal_number)
        _, err = proc.communicate(timeout=60)
        code = proc.returncode
        allowed = {0, 1, 130 if case.signal_number == signal.SIGINT else 128 + case.signal_number}
        assert code in allowed, f"{case}: exit {code}\n{err[-1500:]}"
        assert "Traceback" not in err, f"{case}: traceback\n{err[-3000:]}"
        left = wait_gone(tmpdir, timeout_s=5.0)
        assert not left, f"{case}: processes left: {left}"
        assert temp_left(tmpdir) == [], f"{case}: temporary files left: {temp_left(tmpdir)}"
        if case.command == "demo":
            _check_one_run(work / "out", before)
    finally:
        proc.kill()
        kill_all(tmpdir)
        assert not processes_of(tmpdir)


# ------------------------------------------------------------------- concurrent runs, one folder
@dataclass
class ConcurrentCase:
    files_a: list[str]
    files_b: list[str]
    runs: int
    victim: str
    signal_number: int
    delay_s: float
    argv: list[str] = field(default_factory=list)


@st.composite
def concurrent_case(draw) -> ConcurrentCase:
    names = st.lists(st.sampled_from(["plan.json", "trajectory.json", "trajectory.csv", "demo.gif",
                                      "recording.mp4", "extra.txt"]), min_size=1, max_size=6, unique=True)
    return ConcurrentCase(draw(names), draw(names), draw(st.integers(1, 8)), draw(st.sampled_from("ab")),
                          int(draw(st.sampled_from([signal.SIGTERM, signal.SIGINT, signal.SIGHUP]))),
                          draw(st.floats(0.0, 0.3)))


def _committer(out: str, tag: str, names: list[str], runs: int, ready: int) -> None:  # a forked child's life
    code = 1
    try:
        from vkc_up.termination import Terminated, termination_raises
        from vkc_up.pipeline.run_folder import SUMMARY, staged_run

        try:
            with termination_raises():  # as the CLI's main: the signals raise from here on
                os.write(ready, b"r")
                for _ in range(runs):
                    with staged_run(out) as folder:
                        for name in names:
                            (folder.stage / name).write_text(f"{folder.run_id}:{tag}")
                        outputs = {n: str(folder.final(n)) for n in [*names, SUMMARY]}
                        (folder.stage / SUMMARY).write_text(json.dumps({"run_id": folder.run_id,
                                                                        "outputs": outputs}))
            code = 0
        except Terminated as stop:
            code = 128 + stop.signal_number
        except KeyboardInterrupt:
            code = 130
    finally:
        os._exit(code)  # never back into the test runner's code


def run_concurrent_case(box: Sandbox, case: ConcurrentCase) -> None:
    """Two processes commit runs into one folder; one is signalled; the folder holds one whole run."""
    work = box.reset()
    out = work / "out"
    out.mkdir()
    (out / "notes.txt").write_text("the user's")
    case.argv = [f"a={case.files_a}", f"b={case.files_b}", f"runs={case.runs}", f"victim={case.victim}"]
    pids = {}
    for tag, names in (("a", case.files_a), ("b", case.files_b)):
        r, w = os.pipe()
        pid = os.fork()
        if pid == 0:
            os.close(r)
            _committer(str(out), tag, names, case.runs, w)
        os.close(w)
        os.read(r, 1)  # its handlers are in place (or it died: then the read returns at once)
        os.close(r)
        pids[tag] = pid
    time.sleep(case.delay_s)
    with contextlib.suppress(ProcessLookupError):
        os.kill(pids[case.victim], case.signal_number)
    codes = {tag: os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1]) for tag, pid in pids.items()}
    sig = case.signal_number
    assert codes[case.victim] in (0, 130 if sig == signal.SIGINT else 128 + sig), codes
    assert codes["b" if case.victim == "a" else "a"] == 0, codes
    names = sorted(os.listdir(out))
    assert not any(n.startswith(".vkc-run-") for n in names), f"staging folder left: {names}"
    assert (out / "notes.txt").read_text() == "the user's"
    summary = json.loads((out / "summary.json").read_text())
    listed = {Path(p).name for p in summary["outputs"].values()}
    assert set(names) == listed | {"notes.txt"}, f"a mixed folder: {names} vs {sorted(listed)}"
    for name in listed - {"summary.json"}:
        assert (out / name).read_text().startswith(summary["run_id"]), f"{name} is of another run"


FAMILIES = {
    "special": (special_case, run_file_case),
    "huge": (huge_case, run_file_case),
    "signals": (signal_case, run_signal_case),
    "concurrent": (concurrent_case, run_concurrent_case),
}
