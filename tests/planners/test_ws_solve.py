"""width_search.solve: the three variants on generated tasks, statistics, bad input, timeouts, crashes."""

import os
import tempfile
from pathlib import Path

import pytest
from unified_planning.io import PDDLReader

from vkc_up.domains import build_problem
from vkc_up.scene.generators import arena, drawer, rearrange
from vkc_up.errors import PlanningError
from vkc_up.planners import strips as strips_module
from vkc_up.planners.lapkt_isolation import POOL, LapktCrashed, LapktWorker
from vkc_up.planners.width_search import LOCAL_SEARCH, WidthSearchOptions, parse_planner, solve

DATA = Path(__file__).parent / "data"


@pytest.mark.parametrize("planner", ["iws", "siw", "bfws", "bfws:search=BFWS-f5",
                                     "siw:grounder=fd,match_tree=true"])
def test_variants_solve_vkc_rearrangement(planner):
    problem = build_problem(rearrange(3, seed=2), "vkc")
    res = solve(problem, planner, timeout_s=20, domain="vkc", time_build_s=0.25)
    assert res.status == "solved", res.message
    s = res.stats
    assert s.plan_length == len(res.plan) > 0
    assert s.nodes_generated > 0 and s.nodes_expanded > 0
    assert s.time_total_s == pytest.approx(0.25 + s.time_ground_s + s.time_search_s)
    assert s.time_validate_s > 0  # the plan went through UP's validator
    import gc

    assert gc.isenabled()  # grounding runs without the cyclic collector, which comes back on
    assert res.up_plan is not None and len(res.up_plan.actions) == s.plan_length
    assert all(step.startswith(("(pick-vkc ", "(place-vkc ")) for step in res.plan)
    assert res.domain == "vkc" and res.planner == planner


def test_iws_reports_the_width_or_the_breadth_first_fallback():
    res = solve(build_problem(drawer(), "vkc"), "iws")
    assert res.solved and res.stats.width == 1 and res.stats.extra["solved_by"] == "iw"
    # rearrange(3, seed=0) needs width 2: with max_width=1 the paper's recipe falls back to BrFS
    res = solve(build_problem(rearrange(3, seed=0), "vkc"), "iws:max_width=1", timeout_s=20)
    assert res.solved
    assert [st["kind"] for st in res.stats.extra["stages"]] == ["iw", "brfs"]
    assert [st["solved"] for st in res.stats.extra["stages"]] == [False, True]
    assert res.stats.extra["solved_by"] == "brfs" and res.stats.width is None
    assert res.stats.nodes_generated == sum(st["generated"] for st in res.stats.extra["stages"])


def test_default_bfws_falls_back_from_stage_0_and_1_bfws_to_the_goal_count_search():
    # rearrange(6, seed=1), conventional: width 1 (in this process, then LAPKT's 1-BFWS) prunes every
    # way to the goal; BFWS(w, #g) solves it
    problem = build_problem(rearrange(6, seed=1), "conventional")
    res = solve(problem, "bfws", timeout_s=20)
    assert res.solved and res.stats.time_validate_s > 0
    stages = res.stats.extra["stages"]
    assert [(st["search"], st["solved"]) for st in stages] == [
        (LOCAL_SEARCH, False), ("1-BFWS", False), ("BFWS-goalcount-only", True)]
    assert res.stats.nodes_generated == sum(st["generated"] for st in stages)
    # a task stage 0 solves ends there, without LAPKT
    res = solve(build_problem(rearrange(3, seed=2), "vkc"), "bfws", timeout_s=20)
    assert res.solved and [st["search"] for st in res.stats.extra["stages"]] == [LOCAL_SEARCH]
    assert res.stats.extra["solved_by"] == "local"


def test_k_bfws_alone_stays_reachable_by_name():
    res = solve(build_problem(rearrange(6, seed=1), "conventional"), "bfws:search=k-BFWS", timeout_s=20)
    assert res.solved
    assert [(st["search"], st["bound"]) for st in res.stats.extra["stages"]] == [("k-BFWS", 2)]


def test_incomplete_variant_reports_not_found_not_unsolvable():
    # IW(1) without the breadth-first fallback on a task that needs width 2
    res = solve(build_problem(rearrange(3, seed=0), "vkc"), "iws:max_width=1,brfs=false")
    assert res.status == "not_found"
    assert "incomplete" in res.message and "max_width=1" in res.message
    assert res.plan == [] and res.stats.nodes_generated > 0


def test_arena_uses_compiled_features_and_validates():
    for encoding in ("vkc", "conventional"):
        res = solve(build_problem(arena(), encoding), "bfws", timeout_s=20, domain=encoding)
        assert res.solved, res.message
        assert res.stats.plan_length >= 10


def test_adl_pddl_is_solved_and_mapped_back():
    problem = PDDLReader().parse_problem(str(DATA / "features_domain.pddl"), str(DATA / "features_p1.pddl"))
    res = solve(problem, "iws", timeout_s=20)
    assert res.solved, res.message
    assert {s.split()[0] for s in res.plan} <= {"(move", "(pick", "(drop", "(sweep"}


def test_goal_true_initially_gives_empty_plan():
    problem = PDDLReader().parse_problem_string(
        (DATA / "vkc_domain.pddl").read_text(),
        "(define (problem done) (:domain rearrange-vkc) (:objects b - object t1 - location v - chain)"
        " (:init (free v) (at b t1) (occupied t1)) (:goal (at b t1)))",
    )
    res = solve(problem, "siw")
    assert res.solved and res.plan == [] and res.stats.plan_length == 0


@pytest.mark.parametrize(
    "planner, match",
    [
        ("iwz", "unknown width-search planner 'iwz'"),
        ("iws:max_width=0", "max_width must be a whole number >= 1"),
        ("siw:max_width=-2", "max_width must be a whole number >= 1"),
        ("iws:depth=3", "unknown option 'depth'"),
        ("bfws:search=fancy", "unknown BFWS search 'fancy'"),
        ("bfws:max_width=3", "bfws supports max_width 1 or 2"),
        ("iws:brfs=maybe", "needs true/false"),
        ("iws:max_width=two", "needs a whole number"),
        ("", "non-empty string"),
    ],
)
def test_bad_planner_strings(planner, match):
    with pytest.raises(PlanningError, match=match):
        parse_planner(planner)


@pytest.mark.parametrize("timeout", [0, -1.0, float("inf"), float("nan")])
def test_bad_time_limits(timeout):
    problem = build_problem(rearrange(2, seed=0), "vkc")
    with pytest.raises(PlanningError, match="time limit must be a finite number of seconds > 0"):
        solve(problem, "siw", timeout_s=timeout)


def test_options_dataclass_validates():
    assert parse_planner("iws:3").max_width == 3
    with pytest.raises(PlanningError, match="unknown width-search variant 'dfs'"):
        WidthSearchOptions(variant="dfs")


def test_timeout_kills_the_search_and_the_next_solve_works():
    # BrFS on the conventional 8-object task runs for minutes; the limit must cut it.
    problem = build_problem(rearrange(8, seed=0), "conventional")
    res = solve(problem, "iws:max_width=1", timeout_s=0.5, domain="conventional")
    assert res.status == "timeout"
    assert "time limit of 0.5 s" in res.message
    s = res.stats
    assert res.plan == [] and res.up_plan is None
    assert s.time_total_s == pytest.approx(s.time_build_s + s.time_ground_s + s.time_search_s)
    assert s.time_ground_s + s.time_search_s >= 0.5 * 0.99  # stopped by the limit, not before it
    assert solve(build_problem(rearrange(2, seed=0), "vkc"), "siw").solved


def test_lapkt_segfault_becomes_an_error_row(monkeypatch):
    # the streamed hand-over (no conditional effects): corrupt the task at its end
    real = strips_module.StripsStream.finish

    def corrupt(self):
        st = real(self)
        st.goal = [10**6]  # an atom LAPKT does not have: it dereferences garbage and segfaults
        st.init = []
        return st

    monkeypatch.setattr(strips_module.StripsStream, "finish", corrupt)
    res = solve(build_problem(rearrange(2, seed=0), "vkc"), "siw")
    assert res.stats.extra["streamed"]
    assert res.status == "error"
    assert "LAPKT crashed with signal 11 (SIGSEGV)" in res.message
    monkeypatch.undo()
    assert solve(build_problem(rearrange(2, seed=0), "vkc"), "siw").solved


def test_lapkt_segfault_on_a_batch_hand_over_becomes_an_error_row(monkeypatch):
    # conditional effects: compiled once grounding is done, then handed over in one go
    real = strips_module.compile_strips

    def corrupt(task):
        st = real(task)
        st.goal = [10**6]
        st.init = []
        return st

    monkeypatch.setattr(strips_module, "compile_strips", corrupt)
    problem = PDDLReader().parse_problem(str(DATA / "features_domain.pddl"), str(DATA / "features_p1.pddl"))
    res = solve(problem, "bfws", timeout_s=20)
    assert not res.stats.extra["streamed"]
    assert res.status == "error" and "signal 11" in res.message
    monkeypatch.undo()
    assert solve(problem, "bfws", timeout_s=20).solved


#: the staged default without its stage 0, so that the task goes to the LAPKT worker
LAPKT_DUAL = "bfws:local=false"


def _kill_worker_after_first_actions(monkeypatch, times: int):
    """Make the worker die (SIGKILL) right after it received the first actions of the next
    ``times`` streamed tasks; returns the list of killed pids."""
    import signal

    from vkc_up.planners import lapkt_isolation

    real = lapkt_isolation.StreamedTask.push
    killed: list[int] = []

    def push(self, message):
        real(self, message)
        if message["cmd"] == "actions" and len(killed) < times and self.worker.pid_alive():
            pid = self.worker.proc.pid
            if pid not in killed:
                killed.append(pid)
                os.kill(pid, signal.SIGKILL)

    monkeypatch.setattr(lapkt_isolation.StreamedTask, "push", push)
    monkeypatch.setattr(lapkt_isolation.LapktWorker, "pid_alive", lambda self: self.alive, raising=False)
    return killed


def test_streamed_hand_over_survives_a_crash_of_a_reused_worker(monkeypatch):
    problem = build_problem(rearrange(8, seed=1), "vkc")
    POOL.close_all()
    # LAPKT's node counts can depend (by a few nodes) on what its process solved before, so the
    # reference is a fresh worker's, like the one the crashed hand-over is replayed in
    reference = solve(problem, LAPKT_DUAL)  # and it leaves a used worker in the pool
    assert reference.solved and reference.stats.extra["streamed"]
    killed = _kill_worker_after_first_actions(monkeypatch, 1)
    res = solve(problem, LAPKT_DUAL)
    assert len(killed) == 1
    assert res.solved, res.message
    assert len(res.stats.extra["crashes"]) == 1  # replayed in a fresh worker
    assert res.plan == reference.plan
    assert res.stats.nodes_generated == reference.stats.nodes_generated


def test_streamed_hand_over_crash_in_a_fresh_worker_is_an_error_row(monkeypatch):
    POOL.close_all()  # the next solve starts a fresh worker
    killed = _kill_worker_after_first_actions(monkeypatch, 1)
    res = solve(build_problem(rearrange(8, seed=1), "vkc"), LAPKT_DUAL)
    assert len(killed) == 1
    assert res.status == "error" and "signal 9" in res.message
    monkeypatch.undo()
    assert solve(build_problem(rearrange(2, seed=0), "vkc"), LAPKT_DUAL).solved


def test_streamed_task_that_needs_no_search_leaves_the_worker_usable():
    # the goal holds initially: the worker got the atoms and actions, then is told to drop them
    from unified_planning.model import Fluent, InstantaneousAction, Problem
    from unified_planning.shortcuts import BoolType, Not

    pb = Problem("done")
    p, q = Fluent("p", BoolType()), Fluent("q", BoolType())
    pb.add_fluent(p, default_initial_value=True)
    pb.add_fluent(q, default_initial_value=False)
    a = InstantaneousAction("a")
    a.add_precondition(p)
    a.add_effect(q, True)
    pb.add_action(a)
    pb.add_goal(Not(q))
    solve(build_problem(rearrange(2, seed=0), "vkc"), LAPKT_DUAL)
    pid = POOL._idle[-1].proc.pid
    res = solve(pb, LAPKT_DUAL)
    assert res.solved and res.plan == [] and res.stats.extra["streamed"]
    after = solve(build_problem(rearrange(2, seed=0), "vkc"), LAPKT_DUAL)
    assert after.solved and POOL._idle[-1].proc.pid == pid  # the same worker, still in step


def test_worker_crash_and_cleanup():
    worker = LapktWorker()
    tmpdir = worker.tmpdir
    assert os.path.isdir(tmpdir)
    with pytest.raises(LapktCrashed, match="signal 11"):
        worker.run([{"kind": "siw", "bound": 2}],
                   {"atoms": ["(p)"], "actions": [("a0", (), (0,), ())], "init": [], "goal": [99999]}, 10)
    assert not worker.alive and not os.path.exists(tmpdir)


def test_nothing_is_left_in_the_temp_folder():
    before = {d for d in os.listdir(tempfile.gettempdir()) if d.startswith("vkc_up_lapkt_")}
    solve(build_problem(rearrange(2, seed=1), "vkc"), "bfws")
    POOL.close_all()
    after = {d for d in os.listdir(tempfile.gettempdir()) if d.startswith("vkc_up_lapkt_")}
    assert after <= before


def test_actions_without_preconditions_and_empty_initial_state():
    # LAPKT segfaults on both; compile_strips adds an always-true atom so that they solve.
    from unified_planning.model import Fluent, InstantaneousAction, Object, Problem
    from unified_planning.shortcuts import BoolType, Equals, Not, UserType

    pb = Problem("edge")
    Loc = UserType("loc")
    a, b = Object("a", Loc), Object("b", Loc)
    pb.add_objects([a, b])
    at = Fluent("at", BoolType(), l=Loc)
    switch = Fluent("switch", BoolType())
    pb.add_fluent(at, default_initial_value=False)
    pb.add_fluent(switch, default_initial_value=False)
    flip = InstantaneousAction("flip")  # no precondition
    flip.add_effect(switch, True)
    pb.add_action(flip)
    put = InstantaneousAction("put", x=Loc)
    put.add_precondition(switch)
    put.add_effect(at(put.parameter("x")), True)
    pb.add_action(put)
    go = InstantaneousAction("go", x=Loc, y=Loc)
    x, y = go.parameters
    go.add_precondition(at(x))
    go.add_precondition(Not(Equals(x, y)))
    go.add_effect(at(y), True)
    go.add_effect(at(x), False)
    pb.add_action(go)
    pb.add_goal(at(b))
    pb.add_goal(Not(at(a)))  # nothing is true initially
    for planner in ("iws", "siw", "bfws"):
        res = solve(pb, planner, timeout_s=20)
        assert res.solved, (planner, res.message)
        assert res.plan[0] == "(flip)"


def test_worker_removes_its_folder_when_the_parent_goes_away():
    # a process-pool child ends with os._exit (no atexit): its LAPKT worker sees EOF and cleans up
    worker = LapktWorker()
    worker.ensure_ready()
    tmpdir = worker.tmpdir
    worker.proc.stdin.close()
    worker.proc.wait(timeout=20)
    assert not os.path.exists(tmpdir)
    worker.kill()


def test_padding_atoms_change_no_search():
    # never-true atoms in no action: the same plan and node counts from LAPKT
    from vkc_up.planners.grounding import ground
    from vkc_up.planners.strips import PAD_ATOM, compile_strips

    st = compile_strips(ground(build_problem(rearrange(6, seed=2), "vkc"))[1])
    task = st.to_lapkt()
    padded = dict(task, atoms=task["atoms"] + [PAD_ATOM.format(i) for i in range(100)])
    worker = LapktWorker()
    try:
        for stages in ([{"kind": "bfws", "bound": 2, "search": "k-BFWS"}], [{"kind": "siw", "bound": 2}]):
            a, b = (worker.run(stages, t, 30)["stages"][0] for t in (task, padded))
            assert a["solved"] and a["plan"] == b["plan"]
            assert a["stats"]["generated"] == b["stats"]["generated"]
    finally:
        worker.close()


@pytest.mark.slow
def test_a_stage_over_its_memory_budget_gives_way_to_the_next():
    from vkc_up.planners.grounding import ground
    from vkc_up.planners.strips import compile_strips

    task = compile_strips(ground(build_problem(rearrange(16, seed=0), "conventional"))[1]).to_lapkt()
    goalcount = {"kind": "bfws", "bound": 1, "search": "BFWS-goalcount-only"}
    worker = LapktWorker()
    try:
        # 1 MiB beyond what the fresh worker holds cannot hold the search's nodes: the stage stops
        # unsolved, the next one runs in the same worker and solves the task
        tight = worker.run([dict(goalcount, memory_budget_mb=1), goalcount], task, 60)["stages"]
        assert [(st["solved"], st["over_budget"]) for st in tight] == [(False, True), (True, False)]
        # and the worker keeps working, with the budget lifted
        roomy = worker.run([dict(goalcount, memory_budget_mb=1024)], task, 60)["stages"]
        assert roomy[0]["solved"] and not roomy[0]["over_budget"]
        assert roomy[0]["plan"] == tight[1]["plan"]
    finally:
        worker.close()


def test_node_counts_do_not_depend_on_what_the_worker_solved_before():
    # LAPKT sizes static scratch sets by the first task a process solves; a larger task in the same
    # worker overran them (heap corruption, perturbed counts). Workers now size BFWS's at start-up
    # and give SIW tasks larger than their first to a fresh worker.
    def run(m, seed, planner):
        res = solve(build_problem(rearrange(m, seed=seed), "vkc"), planner)
        assert res.solved
        # SIW still corrupts a reused worker now and then (recovered in a fresh one); BFWS must not
        assert planner == "siw" or "crashes" not in res.stats.extra
        return res.stats.nodes_generated, POOL._idle[-1].proc.pid

    for planner in (LAPKT_DUAL, "siw"):
        POOL.close_all()
        fresh, _ = run(12, 1, planner)
        POOL.close_all()
        _, small_pid = run(2, 0, planner)
        grown, grown_pid = run(12, 1, planner)
        assert grown == fresh, planner
        # bfws: the worker was sized at start-up and is kept; siw: a worker sized for 2 objects is not
        assert (grown_pid == small_pid) == (planner == LAPKT_DUAL), planner
        if planner == LAPKT_DUAL:
            _, again_pid = run(3, 0, planner)
            assert again_pid == grown_pid  # a smaller task fits


def test_worker_fits_only_tasks_no_larger_than_its_first():
    from vkc_up.planners.lapkt_worker import WARM_UP_ATOMS

    worker = LapktWorker()
    try:
        worker.ensure_ready()
        assert worker.sized["bfws"][0] == WARM_UP_ATOMS  # sized by the start-up task
        assert worker.fits(["bfws"], WARM_UP_ATOMS, 10**6) and not worker.fits(["bfws"], WARM_UP_ATOMS + 1, 1)
        assert worker.fits(["siw"], 10**6, 10**6)  # nothing sized yet
        worker.note_solved(["siw"], 400, 500)
        worker.note_solved(["siw"], 9000, 9000)  # the first size stays
        assert worker.fits(["siw"], 10**6, 500) and not worker.fits(["siw"], 10, 501)
        assert worker.fits(["iw", "brfs"], 10**6, 10**6)  # no static state
    finally:
        worker.close()


@pytest.mark.parametrize("encoding", ["vkc", "conventional"])
def test_streamed_and_one_shot_hand_over_give_the_same_search(encoding):
    problem = build_problem(rearrange(5, seed=2), encoding)
    streamed = solve(problem, LAPKT_DUAL, timeout_s=30)
    one_shot = solve(problem, LAPKT_DUAL + ",stream=false", timeout_s=30)
    assert streamed.stats.extra["streamed"] and not one_shot.stats.extra["streamed"]
    assert streamed.solved and one_shot.solved
    assert streamed.plan == one_shot.plan
    assert streamed.stats.nodes_generated == one_shot.stats.nodes_generated


@pytest.fixture(scope="module")
def rearrange_256():
    return build_problem(rearrange(256, seed=0), "vkc")


@pytest.mark.parametrize("limit_s", [0.3, 1.0])
def test_a_time_limit_during_grounding_or_stage_0_is_a_timeout_row(rearrange_256, limit_s):
    # 256 objects: grounding and stage 0 take seconds, so the limit falls in one of them (0.3 s in
    # grounding, 1 s in stage 0 on a fast machine); the row's times cover the whole limit either way
    res = solve(rearrange_256, "bfws", timeout_s=limit_s)
    assert res.status == "timeout" and res.plan == []
    s = res.stats
    assert s.time_total_s == pytest.approx(s.time_build_s + s.time_ground_s + s.time_search_s)
    assert s.time_ground_s + s.time_search_s >= limit_s * 0.99


def test_a_time_limit_stops_the_grounding_itself(rearrange_256):
    # stage 0 first, the stream only compiles: it checks the limit between chunks, so grounding stops
    # part-way (no action count recorded) instead of running to its end before the limit is looked at
    res = solve(rearrange_256, "bfws", timeout_s=0.05)
    assert res.status == "timeout" and "while grounding" in res.message
    assert "ground_actions" not in res.stats.extra
