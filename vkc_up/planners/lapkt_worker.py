"""The child process that runs LAPKT searches (standalone: imports only the standard library and lapkt).

LAPKT's C++ planners print their statistics on ``std::cout``, write the plan to a file, have no time
limit, and crash (SIGSEGV) on inputs they do not expect. So they run here, in a separate process that
:mod:`vkc_up.planners.lapkt_isolation` starts once and reuses: the parent sends a compiled STRIPS task
(plain lists of integers) down a pipe, this process feeds it to LAPKT through its STRIPS interface,
captures the C++ output in a file in the parent's temporary folder, parses the statistics and sends
back a small dict. A crash or a timeout kills only this process; the parent restarts it.

Protocol (both directions): a 4-byte big-endian length, then a pickled object. A one-shot request is
``{"stages": [...], "task": {...}, "tmpdir": str}``; a streamed one is a sequence of messages,
``{"cmd": "begin", "stages": [...]}``, ``{"cmd": "atoms", "atoms": [...]}``, any number of
``{"cmd": "actions", "flat": array("i")}`` (see ``vkc_up.planners.strips.encode_actions``) loaded into
LAPKT as they arrive, then ``{"cmd": "end", "init": [...], "goal": [...]}`` (search) or
``{"cmd": "abort"}`` (drop it); a new ``begin`` discards an unfinished stream. Only ``end``, ``abort``
and one-shot requests are answered: ``{"ok": True, ...}`` or ``{"ok": False, "error": str}``.

This file is run as a script (``python lapkt_worker.py``), never imported by the parent, so that the
child's start-up does not pay for importing unified-planning or vkc_up.
"""

from __future__ import annotations

import os
import sys

# Run as a script, Python puts this file's folder first on sys.path: drop it so that sibling modules
# never shadow the standard library or lapkt.
_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:] = [p for p in sys.path if os.path.abspath(p or ".") != _HERE]

import pickle  # noqa: E402
from contextlib import contextmanager  # noqa: E402
import re  # noqa: E402
import struct  # noqa: E402
import time  # noqa: E402

_NUM = r"([0-9]+(?:\.[0-9]*)?(?:e[-+]?[0-9]+)?)"
_PATTERNS = {
    "generated": re.compile(r"Nodes generated during search:\s*" + _NUM),
    "expanded": re.compile(r"Nodes expanded during search:\s*" + _NUM),
    "width": re.compile(r"Max novelty expanded:\s*" + _NUM),
    "max_ef_width": re.compile(r"Max ef\. width:\s*" + _NUM),
    "lapkt_time": re.compile(r"Total time:\s*" + _NUM),
}


def _read_exact(fd: int, n: int) -> bytes | None:
    chunks = []
    while n:
        chunk = os.read(fd, n)
        if not chunk:
            return None
        chunks.append(chunk)
        n -= len(chunk)
    return b"".join(chunks)


def _send(fd: int, obj) -> None:
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    view = memoryview(struct.pack(">I", len(data)) + data)
    while view:
        written = os.write(fd, view)
        view = view[written:]


def _load(planner_cls, task: dict):
    """Feed one compiled STRIPS task to a fresh LAPKT planner object.

    Order matters to LAPKT: every atom first, then ``create_negated_fluents`` (it sizes an internal
    table that ``add_effect`` and ``finalize_actions`` index into; without it they read out of bounds),
    then the actions, the initial state and the goal, then ``finalize_actions``. The task carries no
    negated literals (the parent compiled them into complementary atoms), so no negated fluent is made.
    """
    p = planner_cls()
    for name in task["atoms"]:
        p.add_atom(name)
    p.create_negated_fluents()
    for i, (name, pre, add, dele) in enumerate(task["actions"]):
        p.add_action(name, False)
        p.add_precondition(i, [(a, False) for a in pre])
        p.add_effect(i, [(a, False) for a in add] + [(a, True) for a in dele])
    p.set_init([(a, False) for a in task["init"]])
    p.set_goal([(a, False) for a in task["goal"]])
    p.finalize_actions()
    p.ignore_action_costs = True
    return p


def _planner_class(kind: str):
    from lapkt.core.lib import planner as lapkt_planner

    return {
        "iw": lapkt_planner.IW_Planner,
        "siw": lapkt_planner.SIW_Planner,
        "brfs": lapkt_planner.BRFS_Planner,
        "bfws": lapkt_planner.BFWS,
    }[kind]


class _Stream:
    """A task arriving in pieces (``begin``, ``atoms``, ``actions``..., ``end``), loaded into the first
    stage's LAPKT planner as it arrives, while the parent is still grounding.

    The order of LAPKT calls is that of :func:`_load`: every atom (one ``atoms`` message), then
    ``create_negated_fluents``, the actions as they arrive, and at ``end`` the initial state, the goal
    and ``finalize_actions``.
    """

    def __init__(self, request: dict) -> None:
        self.stages = request["stages"]
        self.planner = None
        self.atoms: list[str] = []
        self.actions: list = []
        self.error: str | None = None
        self.load_s = 0.0
        self.load_cpu = 0.0
        self._pos: list = []
        self._neg: list = []

    def _timed(self, fn, *args) -> None:
        if self.error is not None:
            return
        c0, t0 = time.process_time(), time.perf_counter()
        try:
            fn(*args)
        except Exception as exc:  # reported at "end"
            self.error = f"{type(exc).__name__}: {exc}"
        self.load_s += time.perf_counter() - t0
        self.load_cpu += time.process_time() - c0

    def _atoms(self, names: list[str]) -> None:
        if self.planner is None:
            self.planner = _planner_class(self.stages[0]["kind"])()
        if self.atoms:
            raise ValueError("the atoms arrived twice")
        for name in names:
            self.planner.add_atom(name)
        self.planner.create_negated_fluents()
        self.atoms.extend(names)
        n = len(self.atoms)
        self._pos = [(a, False) for a in range(n)]
        self._neg = [(a, True) for a in range(n)]

    def _actions(self, flat) -> None:
        if self.planner is None:
            raise ValueError("actions arrived before the atoms")
        p, pos, neg, actions = self.planner, self._pos, self._neg, self.actions
        add_action, add_pre, add_eff = p.add_action, p.add_precondition, p.add_effect
        data = flat.tolist()
        k, end = 0, len(data)
        while k < end:
            n = data[k]
            pre = data[k + 1:k + 1 + n]
            k += 1 + n
            n = data[k]
            add = data[k + 1:k + 1 + n]
            k += 1 + n
            n = data[k]
            dele = data[k + 1:k + 1 + n]
            k += 1 + n
            i = len(actions)
            name = f"a{i}"
            add_action(name, False)
            add_pre(i, [pos[a] for a in pre])
            effects = [pos[a] for a in add]
            effects.extend(neg[a] for a in dele)
            add_eff(i, effects)
            actions.append((name, pre, add, dele))

    def _end(self, request: dict) -> None:
        if self.planner is None:
            raise ValueError("the task ended before its atoms arrived")
        p = self.planner
        p.set_init([(a, False) for a in request["init"]])
        p.set_goal([(a, False) for a in request["goal"]])
        p.finalize_actions()
        p.ignore_action_costs = True

    def feed(self, request: dict) -> None:
        cmd = request["cmd"]
        if cmd == "atoms":
            self._timed(self._atoms, request["atoms"])
        elif cmd == "actions":
            self._timed(self._actions, request["flat"])
        else:
            self._timed(self._end, request)

    def task(self, request: dict) -> dict:
        """The task in the one-shot form (for the stages after the first)."""
        return {"atoms": self.atoms, "actions": self.actions, "init": request["init"], "goal": request["goal"]}


@contextmanager
def _memory_budget(budget_mb):
    """Let the block allocate at most ``budget_mb`` MiB more address space (None: no budget).

    The soft ``RLIMIT_AS`` is lowered to the current size plus the budget (never above the limit in
    force) and restored afterwards, so that LAPKT's allocation beyond it raises ``std::bad_alloc``
    (Python's ``MemoryError``). A budget in memory is a budget in search nodes: unlike a time
    budget it ends the stage at the same point on a busy machine as on an idle one. It bounds the
    growth of the address space: heap the process freed earlier (an earlier, larger search in the
    same worker) is reused first, so a reused worker may give the stage somewhat more nodes.
    """
    if not budget_mb or not os.path.exists("/proc/self/statm"):
        yield
        return
    import resource

    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    with open("/proc/self/statm", encoding="ascii") as fh:
        size = int(fh.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    cap = size + (int(budget_mb) << 20)
    for limit in (soft, hard):
        if limit != resource.RLIM_INFINITY:
            cap = min(cap, limit)
    resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def _solve_within_budget(p, budget_mb) -> bool:
    """Run the search; True when it stopped at its memory budget (std::bad_alloc), which then gives way
    to the next stage. Without a budget a failed allocation is an error of the request."""
    try:
        with _memory_budget(budget_mb):
            p.solve()
    except MemoryError:
        if not budget_mb:
            raise
        return True
    return False


def _run_stage(stage: dict, task: dict | None, tmpdir: str, n: int, loaded=None) -> dict:
    """Run one search stage; ``loaded`` is ``(planner, load_s, load_cpu_s)`` of a streamed task."""
    kind = stage["kind"]
    log_path = os.path.join(tmpdir, f"lapkt_{n}.log")
    plan_path = os.path.join(tmpdir, f"plan_{n}.ipc")
    out_path = os.path.join(tmpdir, f"stdout_{n}.txt")
    c0 = time.process_time()
    t0 = time.perf_counter()
    if loaded is not None:
        p, load_s, load_cpu = loaded
        c0 -= load_cpu
        t0 -= load_s
    else:
        p = _load(_planner_class(kind), task)
    cpu_load = time.process_time() - c0
    p.log_filename = log_path
    p.plan_filename = plan_path
    if kind in ("iw", "siw"):
        p.iw_bound = int(stage["bound"])
    if kind == "bfws":
        p.search = stage["search"]
        p.max_novelty = int(stage["bound"])
        p.verbose = False
        if stage.get("cost_bound"):  # actions cost 1 (costs are ignored): a bound on the plan length
            p.cost_bound = float(stage["cost_bound"])
    # Capture the C++ std::cout / std::cerr of this stage in a file.
    sys.stdout.flush()
    saved = os.dup(1), os.dup(2)
    out_fd = os.open(out_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    os.dup2(out_fd, 1)
    os.dup2(out_fd, 2)
    try:
        t1 = time.perf_counter()
        p.setup(bool(stage.get("match_tree", False)))
        over_budget = _solve_within_budget(p, stage.get("memory_budget_mb"))
        t2 = time.perf_counter()
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        os.close(saved[0])
        os.close(saved[1])
        os.close(out_fd)
    with open(out_path, encoding="utf-8", errors="replace") as fh:
        out = fh.read()
    plan = []
    if os.path.exists(plan_path):
        with open(plan_path, encoding="utf-8", errors="replace") as fh:
            plan = [line.strip() for line in fh if line.strip()]
    for path in (log_path, plan_path, out_path):
        if os.path.exists(path):
            os.remove(path)
    stats = {}
    for key, pattern in _PATTERNS.items():
        found = pattern.findall(out)
        if found:
            stats[key] = float(found[-1])
    not_found = ("NOT I-REACHABLE" in out) or ("NOTFOUND" in out) or ("No Solution" in out)
    solved = not over_budget and (bool(plan) or (not not_found and "Plan found" in out))
    return {
        "kind": kind,
        "bound": stage.get("bound"),
        "search": stage.get("search"),
        "solved": solved,
        "over_budget": over_budget,
        "plan": plan,
        "stats": stats,
        "time_load_s": t1 - t0,
        "time_solve_s": t2 - t1,
        "cpu_s": time.process_time() - c0,
        "cpu_load_s": cpu_load,
        "tail": out[-2000:] if not solved else "",
    }


#: atoms of the start-up task that sizes BFWS's static scratch set (see _warm_up)
WARM_UP_ATOMS = 32768


def _warm_up(home: str) -> dict:
    """Solve a tiny BFWS task with :data:`WARM_UP_ATOMS` atoms once, at start-up.

    LAPKT's ``BFWS_2H::rp_fl_achieved`` keeps a function-level ``static`` bit set sized by the first
    task that reaches it (at the root of every k-BFWS / BFWS-f5 search) and never resizes it; a later
    task with more atoms writes past its end. Sizing it here, with a task that has no other cost (one
    action), lets this process take every BFWS task up to that many atoms. Returns the sizes reached,
    ``{"bfws": [atoms, actions]}`` (empty if the warm-up failed: the first real task sizes it then).
    """
    from lapkt.core.lib import planner as lapkt_planner

    plan_path = os.path.join(home, "warm_up.ipc")
    try:
        p = lapkt_planner.BFWS()
        for i in range(WARM_UP_ATOMS):
            p.add_atom(f"(w{i})")
        p.create_negated_fluents()
        p.add_action("a0", False)
        p.add_precondition(0, [(0, False)])
        p.add_effect(0, [(1, False)])
        p.set_init([(0, False)])
        p.set_goal([(1, False)])
        p.finalize_actions()
        p.ignore_action_costs = True
        p.search = "k-BFWS"
        p.max_novelty = 2
        p.verbose = False
        p.log_filename = os.path.join(home, "warm_up.log")
        p.plan_filename = plan_path
        p.setup(False)
        p.solve()
        ok = os.path.exists(plan_path)
        del p
    except Exception:  # the first real task will size it
        return {}
    finally:
        for name in ("warm_up.ipc", "warm_up.log", "execution.details"):
            path = os.path.join(home, name)
            if os.path.exists(path):
                os.remove(path)
    return {"bfws": [WARM_UP_ATOMS, 1]} if ok else {}


def _remove_home(home: str) -> None:
    """Remove this worker's temporary folder (the parent started us in it) when we exit: a parent
    that dies without cleaning up (``os._exit`` in a process pool, SIGKILL) closes our stdin, and we
    must not leave the folder behind."""
    if os.path.basename(home).startswith("vkc_up_lapkt_"):
        import shutil

        os.chdir(os.path.dirname(home))
        shutil.rmtree(home, ignore_errors=True)


def main() -> int:
    home = os.getcwd()
    try:
        return _serve()
    finally:
        _remove_home(home)


def _serve_stream(out_fd: int, stream, request: dict, home: str, n: int):
    """One message of a streamed task; returns the stream state and the stage counter."""
    cmd = request["cmd"]
    if cmd == "begin":
        return _Stream(request), n
    if cmd == "abort":
        _send(out_fd, {"ok": True, "aborted": True})
        return None, n
    if stream is None:
        if cmd == "end":
            _send(out_fd, {"ok": False, "error": "a streamed task ended that never began"})
        return None, n
    t_received = time.perf_counter()
    stream.feed(request)
    if cmd != "end":
        return stream, n
    if stream.error is not None:
        _send(out_fd, {"ok": False, "error": f"loading the task into LAPKT failed: {stream.error}"})
        return None, n
    try:
        os.chdir(home)
        results = []
        for k, stage in enumerate(stream.stages):
            n += 1
            if k == 0:
                res = _run_stage(stage, None, home, n, (stream.planner, stream.load_s, stream.load_cpu))
                stream.planner = None
            else:
                res = _run_stage(stage, stream.task(request), home, n)
            results.append(res)
            if res["solved"]:
                break
        # perf_counter is the system's monotonic clock, comparable with the parent's
        _send(out_fd, {"ok": True, "stages": results, "clock": {"end_received": t_received,
                                                                "replied": time.perf_counter()}})
    except Exception as exc:  # reported to the parent as an error row
        _send(out_fd, {"ok": False, "error": f"{type(exc).__name__}: {exc}"})
    return None, n


def _serve() -> int:
    home = os.getcwd()
    stream = None
    in_fd = 0
    # Replies go through a private copy of the original stdout; fd 1 itself is pointed at a
    # capture file during each search and at /dev/null otherwise, so stray C++ output never
    # corrupts the protocol.
    out_fd = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    import lapkt.core.lib.planner  # noqa: F401  (load the shared library before the first request)

    _send(out_fd, {"ok": True, "ready": True, "pid": os.getpid(), "sized": _warm_up(home)})
    n = 0
    while True:
        header = _read_exact(in_fd, 4)
        if header is None:
            return 0
        data = _read_exact(in_fd, struct.unpack(">I", header)[0])
        if data is None:
            return 0
        request = pickle.loads(data)
        cmd = request.get("cmd")
        if cmd == "quit":
            return 0
        if cmd is not None:
            stream, n = _serve_stream(out_fd, stream if cmd != "begin" else None, request, home, n)
            continue
        try:
            tmpdir = request["tmpdir"]
            os.chdir(tmpdir)  # BFWS writes 'execution.details' into the working folder
            results = []
            for stage in request["stages"]:
                n += 1
                res = _run_stage(stage, request["task"], tmpdir, n)
                results.append(res)
                if res["solved"]:
                    break
            _send(out_fd, {"ok": True, "stages": results})
        except Exception as exc:  # reported to the parent as an error row
            _send(out_fd, {"ok": False, "error": f"{type(exc).__name__}: {exc}"})


if __name__ == "__main__":
    sys.exit(main())
