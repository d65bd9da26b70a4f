"""PDDL files read with Fast Downward's semantics, plans checked on an independent parse, bad input named."""

import json
from pathlib import Path

import pytest

from vkc_up.cli import main
from vkc_up.errors import PlanningError
from vkc_up.planners import read_pddl, solve, solve_files
from vkc_up.planners.pddl_check import check_plan
from vkc_up.planners.pddl_files import read_files

DATA = Path(__file__).parent / "data" / "files"
NESTED = (str(DATA / "nested_domain.pddl"), str(DATA / "nested_p1.pddl"))
DERIVED = (str(DATA / "derived_domain.pddl"), str(DATA / "derived_p1.pddl"))
FD_PLAN = ["(unlatch box)", "(place box opened)", "(takeout cup inside)"]
UP_PLAN = ["(place box closed)", "(takeout cup inside)"]  # valid only in UP's reading


def _check(files, plan):
    check_plan(*read_files(*files), plan)


@pytest.mark.parametrize("planner", ["fd", "bfws", "iws", "siw"])
def test_nested_conditional_effect_under_forall_gives_fast_downwards_plan(planner):
    res = solve_files(*NESTED, planner)
    assert res.status == "solved" and res.plan == FD_PLAN
    assert res.domain == "nested-when" and res.stats.extra["problem"] == "nested-1"


def test_ups_reading_of_the_nested_effect_gives_a_shorter_wrong_plan_the_check_rejects():
    from unified_planning.io import PDDLReader

    problem = PDDLReader().parse_problem(*NESTED)  # UP drops the outer (= ?s Opened) condition
    assert solve(problem, "fd").plan == UP_PLAN
    with pytest.raises(PlanningError, match=r"plan step 2 \(takeout cup inside\): precondition "
                                            r"\(freehandreachable inside\) is false"):
        _check(NESTED, UP_PLAN)


def test_plan_missing_a_goal_is_rejected():
    with pytest.raises(PlanningError, match=r"does not reach the goal: \(holding cup\) is false"):
        _check(NESTED, FD_PLAN[:-1])
    _check(NESTED, FD_PLAN)  # the full plan passes


def test_read_pddl_refuses_ups_misreading_and_names_the_action():
    with pytest.raises(PlanningError, match=r"after \(place box closed\): \(freehandreachable inside\) is "
                                            r"true in UP's reading and false in Fast Downward's"):
        read_pddl(*NESTED)
    problem = read_pddl(DATA.parent / "features_domain.pddl", DATA.parent / "features_p1.pddl")
    assert problem.name == "features-1"


@pytest.mark.parametrize("planner", ["fd", "bfws"])
def test_derived_predicates_and_problem_requirements(planner):
    res = solve_files(*DERIVED, planner)
    assert res.solved and sorted(res.plan) == ["(switch-on l1)", "(switch-on l3)"]
    with pytest.raises(PlanningError, match=r"does not reach the goal: \(lit hall\) is false"):
        _check(DERIVED, ["(switch-on l1)"])
    with pytest.raises(PlanningError, match=r"precondition \(not \(broken l2\)\) is false"):
        _check(DERIVED, ["(switch-on l1)", "(switch-on l2)"])


def _write(tmp_path, domain: str, problem: str) -> tuple[str, str]:
    (tmp_path / "d.pddl").write_text(domain)
    (tmp_path / "p.pddl").write_text(problem)
    return str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl")


ADL = """(define (domain adl) (:requirements :adl :action-costs)
 (:types block) (:predicates (clear ?b - block) (done) (marked ?b - block))
 (:functions (total-cost) - number)
 (:action mark :parameters (?b - block) :precondition (and (clear ?b) (not (marked ?b)))
   :effect (and (marked ?b) (increase (total-cost) 2)))
 (:action finish :parameters ()
   :precondition (and (forall (?b - block) (or (marked ?b) (not (clear ?b))))
                      (exists (?b - block) (marked ?b)))
   :effect (and (done) (increase (total-cost) 1))))"""
ADL_P = """(define (problem adl-1) (:domain ADL) (:objects a b c - block)
 (:init (clear a) (clear c) (= (total-cost) 0)) (:goal (done)) (:metric minimize (total-cost)))"""


@pytest.mark.parametrize("planner", ["fd", "bfws", "iws"])
def test_universal_existential_disjunctive_preconditions_and_costs(tmp_path, planner):
    res = solve_files(*_write(tmp_path, ADL, ADL_P), planner)
    assert res.solved and sorted(res.plan) == ["(finish)", "(mark a)", "(mark c)"]
    assert res.plan[-1] == "(finish)"


GRAPH = """(define (domain graph) (:requirements :strips :derived-predicates :negative-preconditions)
 (:predicates (edge ?a ?b) (conn ?a ?b) (at ?a) (seen ?b))
 (:derived (conn ?a ?b) (or (edge ?a ?b) (exists (?c) (and (edge ?a ?c) (conn ?c ?b)))))
 (:action look :parameters (?a ?b) :precondition (and (at ?a) PRE) :effect (seen ?b)))"""
GRAPH_P = """(define (problem g) (:domain graph) (:objects x y z w)
 (:init (at x) (edge x y) (edge y x) (edge y z)) (:goal (and (seen z) GOAL)))"""


@pytest.mark.parametrize("planner", ["fd", "bfws"])
def test_recursive_derived_predicates_on_a_cyclic_graph(tmp_path, planner):
    files = _write(tmp_path, GRAPH.replace("PRE", "(conn ?a ?b)"), GRAPH_P.replace("GOAL", ""))
    res = solve_files(*files, planner)
    assert res.solved and res.plan == ["(look x z)"]
    with pytest.raises(PlanningError, match=r"precondition \(conn x w\) is false"):
        _check(files, ["(look x w)"])


def test_derived_predicates_lapkt_cannot_compile_are_named_and_fd_solves(tmp_path):
    files = _write(tmp_path, GRAPH.replace("PRE", "(not (conn ?b ?a))"), GRAPH_P.replace("GOAL", "(seen w)"))
    res = solve_files(*files, "fd")
    assert res.solved and sorted(res.plan) in (["(look x w)", "(look x z)"],)
    with pytest.raises(PlanningError, match="derived predicate 'conn' is negated.*use fd"):
        solve_files(*files, "bfws")


def test_incomplete_search_is_not_found_and_proof_is_unsolvable(tmp_path, capsys):
    vkc = (str(DATA.parent / "vkc_domain.pddl"), str(DATA.parent / "vkc_p4.pddl"))
    res = solve_files(*vkc, "iws:max_width=1,brfs=false")
    assert res.status == "not_found" and "incomplete" in res.message
    stuck = _write(tmp_path, "(define (domain stuck) (:predicates (p) (q) (r))\n"
                             " (:action a :parameters () :precondition (p) :effect (q))\n"
                             " (:action b :parameters () :precondition (q) :effect (and (r) (not (p)))))\n",
                   "(define (problem s) (:domain stuck) (:init (p)) (:goal (and (r) (p))))\n")
    for planner in ("fd:astar-blind", "iws"):
        assert solve_files(*stuck, planner).status == "unsolvable"
    code = main(["solve", *vkc, "--planner", "iws:max_width=1,brfs=false", "--json"])
    assert code == 1 and json.loads(capsys.readouterr().out)["status"] == "not_found"


@pytest.mark.parametrize("planner", ["fd", "bfws"])
def test_vkc_up_solve_end_to_end(planner, capsys):
    for files, plan in ((NESTED, FD_PLAN), (DERIVED, None)):
        code = main(["solve", *files, "--planner", planner, "--json"])
        data = json.loads(capsys.readouterr().out)
        assert code == 0 and data["status"] == "solved" and data["stats"]["time_validate_s"] > 0
        if plan is not None:
            assert data["plan"] == plan and data["task"] == "nested-1"


GOOD_D = """(define (domain lights) (:requirements :strips :typing) (:types lamp)
 (:predicates (on ?l - lamp))
 (:action switch-on :parameters (?l - lamp) :precondition (not (on ?l)) :effect (on ?l)))
"""
GOOD_P = "(define (problem two) (:domain lights) (:objects a b - lamp) (:init) (:goal (and (on a) (on b))))\n"

BAD_INPUT = {
    "other-domain": (GOOD_D, GOOD_P.replace("(:domain lights)", "\n(:domain heating)"),
                     r"p\.pddl:2: the problem is for domain 'heating', but .*d\.pddl defines domain 'lights'"),
    "undefined-predicate": (GOOD_D.replace(":effect (on ?l)", ":effect\n (lit ?l)"), GOOD_P,
                            r"d\.pddl:4: undefined predicate 'lit' in action 'switch-on'"),
    "undefined-type": (GOOD_D.replace("(on ?l - lamp)", "(on ?l - bulb)"), GOOD_P,
                       r"d\.pddl:2: undefined type 'bulb'"),
    "unbalanced": (GOOD_D.rstrip()[:-1] + "\n", GOOD_P,
                   r"d\.pddl:4: unbalanced parentheses: the '\(' opened on line 1 is not closed"),
    "not-utf8": (GOOD_D.encode() + b"; caf\xe9\n", GOOD_P, r"d\.pddl:4: not UTF-8 text \(byte 0xe9"),
    "numeric": (GOOD_D.replace(":precondition (not (on ?l))", ":precondition\n (> (power ?l) 0)"), GOOD_P,
                r"d\.pddl:4: numeric fluents are not supported: \(> \(power \?l\) 0\)"),
    "unknown-requirement": (GOOD_D.replace(":typing)", ":typing\n :teleportation)"), GOOD_P,
                            r"d\.pddl:1: unknown requirement ':teleportation'"),
    "empty-negation": (GOOD_D.replace("(not (on ?l))", "(and (not\n ()))"), GOOD_P,
                       r"d\.pddl:3: malformed not: \(not \(\)\) in action 'switch-on'"),
    "durative": (GOOD_D.replace("(:action", "\n(:durative-action"), GOOD_P,
                 r"d\.pddl:4: durative actions \(:durative-action\) are not supported"),
}


@pytest.mark.parametrize("case", sorted(BAD_INPUT))
def test_bad_input_is_one_line_with_file_and_line(tmp_path, capsys, case):
    domain, problem, message = BAD_INPUT[case]
    (tmp_path / "d.pddl").write_bytes(domain if isinstance(domain, bytes) else domain.encode())
    (tmp_path / "p.pddl").write_text(problem)
    before = sorted(tmp_path.iterdir())
    code = main(["solve", str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl"), "--json"])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert __import__("re").search(message, err), err
    assert sorted(tmp_path.iterdir()) == before


def test_twenty_megabyte_file_is_refused(tmp_path, capsys):
    big = tmp_path / "d.pddl"
    with big.open("w") as f:
        f.write(GOOD_D[:-2] + "\n")
        line = "; " + "x" * 1000 + "\n"
        for _ in range(20 * 1024):
            f.write(line)
        f.write(")\n")
    (tmp_path / "p.pddl").write_text(GOOD_P)
    code = main(["solve", str(big), str(tmp_path / "p.pddl")])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert "d.pddl: the domain file is 20." in err and "10 MB cap" in err


def test_supertypes_used_but_not_declared_and_names_in_any_case(tmp_path):
    files = _write(tmp_path, """(define (domain Shelf) (:requirements :typing)
 (:types Book Box - Item)
 (:predicates (On-Shelf ?x - Item) (Free))
 (:action SHELVE :parameters (?x - ITEM) :precondition (FREE) :effect (On-Shelf ?x)))""",
                   """(define (problem S1) (:domain SHELF) (:objects Novel - BOOK Crate - box)
 (:init (free)) (:goal (and (on-shelf novel) (ON-SHELF crate))))""")
    for planner in ("fd", "bfws"):
        res = solve_files(*files, planner)
        assert res.solved and sorted(res.plan) == ["(shelve crate)", "(shelve novel)"]
    _check(files, ["(SHELVE Novel)", "(Shelve CRATE)"])
    with pytest.raises(PlanningError, match=r"'free' is not an object of type 'item'"):
        _check(files, ["(shelve free)"])


def test_search_that_cannot_take_the_task_is_named():
    # lmcut does not support conditional effects; Fast Downward's exit code 34 becomes one line
    citycar = Path(__import__("unified_planning.test.pddl", fromlist=["x"]).__file__).parent / "citycar"
    with pytest.raises(PlanningError, match="does not support conditional effects"):
        solve_files(str(citycar / "domain.pddl"), str(citycar / "problem.pddl"), "fd:'astar(lmcut())'")
    res = solve_files(str(citycar / "domain.pddl"), str(citycar / "problem.pddl"), "bfws", timeout_s=1)
    assert res.status == "timeout" and res.plan == []


def test_deeply_nested_parentheses_are_one_line_not_a_recursion_error(tmp_path):
    """Found by the PDDL fuzzer: 1,000 nested (and ...) forms in a goal overflowed the recursive checks."""
    from vkc_up.planners.pddl_text import MAX_DEPTH

    d = tmp_path / "d.pddl"
    d.write_text("(define (domain x) (:predicates (p)) (:action a :parameters () :precondition () :effect (p)))")
    prob = tmp_path / "p.pddl"
    prob.write_text("(define (problem q) (:domain x) (:init) (:goal " + "(and " * 1000 + "(p)" + ")" * 1000 + "))")
    with pytest.raises(PlanningError, match=f"nested deeper than {MAX_DEPTH} levels"):
        solve_files(str(d), str(prob), "bfws")


def _driver_plan(files, tmp_path, before: list[str], after: list[str]) -> list[str]:
    """Fast Downward's driver itself on the files (translator subprocess, then the search binary)."""
    import subprocess

    from vkc_up.planners.fast_downward import driver_command

    plan = tmp_path / "driver_plan"
    subprocess.run(driver_command() + ["--plan-file", str(plan), "--sas-file", str(tmp_path / "out.sas"),
                                       *before, *files, *after],
                   cwd=tmp_path, check=True, capture_output=True, timeout=120)
    return ["(" + " ".join(ln.strip("()").split()) + ")" for ln in plan.read_text().splitlines()
            if ln.strip() and not ln.startswith(";")]


@pytest.mark.slow
@pytest.mark.parametrize("planner, before, after", [
    ("fd:lazy-gbfs-ff", [], ["--search", "lazy_greedy([ff()], preferred=[ff()])"]),
    ("fd", ["--alias", "lama-first"], []),
])
def test_fd_route_without_the_driver_gives_the_drivers_plan(tmp_path, planner, before, after):
    conv = (str(DATA.parent / "conv_domain.pddl"), str(DATA.parent / "conv_p3.pddl"))
    for files in (conv, NESTED, DERIVED):
        res = solve_files(*files, planner)
        assert res.solved and res.stats.extra["route"] == "fast-downward-translator-in-process"
        assert res.plan == _driver_plan(files, tmp_path, before, after)
        assert res.stats.nodes_generated > 0 and res.stats.time_ground_s > 0


def test_fd_route_statuses_and_errors_are_one_line(tmp_path):
    # a relaxed-unreachable goal: the translator's trivially false task, which the search proves
    never = _write(tmp_path, "(define (domain never) (:predicates (p) (q))\n"
                             " (:action a :parameters () :precondition (q) :effect (p)))\n",
                   "(define (problem n) (:domain never) (:init) (:goal (p)))\n")
    res = solve_files(*never, "fd")
    assert res.status == "unsolvable" and res.plan == [] and "proved" in res.message
    with pytest.raises(PlanningError, match=r"^Fast Downward rejected the planner \"fd:'no_such_search\(\)'\"") as err:
        solve_files(*never, "fd:'no_such_search()'")
    assert "\n" not in str(err.value)
    with pytest.raises(PlanningError, match="unknown Fast Downward preset 'fastest'"):
        solve_files(*never, "fd:fastest")


@pytest.mark.slow
def test_fd_route_timeout_is_a_status_with_every_second_counted(tmp_path):
    citycar = Path(__import__("unified_planning.test.pddl", fromlist=["x"]).__file__).parent / "citycar"
    res = solve_files(str(citycar / "domain.pddl"), str(citycar / "problem.pddl"), "fd:astar-blind",
                      timeout_s=1.5)
    assert res.status == "timeout" and res.plan == []
    assert res.stats.time_total_s >= 1.5 * 0.99  # stopped by the limit, and the whole call counted
    assert res.stats.time_total_s == pytest.approx(res.stats.time_build_s + res.stats.time_ground_s
                                                   + res.stats.time_search_s)


def _processes_naming(text: str) -> list[int]:
    pids = []
    for entry in Path("/proc").iterdir():
        try:
            if entry.name.isdigit() and text in (entry / "cmdline").read_bytes().decode(errors="replace"):
                pids.append(int(entry.name))
        except OSError:
            continue
    return pids


@pytest.mark.slow
def test_fd_search_binary_dies_with_an_interrupted_caller(tmp_path):
    import signal

    from vkc_up.planners import fd_direct

    class Interrupted(Exception):
        pass

    def interrupt(signum, frame):
        raise Interrupted

    citycar = Path(__import__("unified_planning.test.pddl", fromlist=["x"]).__file__).parent / "citycar"
    sas = fd_direct.translate((citycar / "domain.pddl").read_text().splitlines(),
                              (citycar / "problem.pddl").read_text().splitlines())
    plan = str(tmp_path / "interrupted_plan")
    cmd = fd_direct.search_command(None, "astar(blind())", plan)
    previous = signal.signal(signal.SIGALRM, interrupt)
    signal.setitimer(signal.ITIMER_REAL, 1.0)
    try:
        with pytest.raises(Interrupted):
            fd_direct.run_search(cmd, sas, str(tmp_path), None)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    assert _processes_naming(plan) == []
