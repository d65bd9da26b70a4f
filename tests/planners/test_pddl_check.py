"""The independent plan simulator (``vkc_up.planners.pddl_check``), construct by construct.

One small hand-written domain uses every construct the simulator implements -- typed and either-typed
parameters over a type hierarchy and constants, ``and or not imply = exists forall`` conditions,
``forall`` / ``when`` effects evaluated in the state before the action, deletes before adds, derived
predicates (recursive, and one stratified over a negation) and ``total-cost`` -- and each plan below
is valid or invalid by the PDDL semantics, worked out by hand in its comment.
"""

from __future__ import annotations

import pytest

from vkc_up.errors import PlanningError
from vkc_up.planners.pddl_check import PlanChecker, check_plan
from vkc_up.planners.pddl_files import read_files

DOMAIN = """(define (domain lab)
 (:requirements :adl :derived-predicates :action-costs)
 (:types room - place tool - item gadget - tool)
 (:constants hall - room spanner - tool)
 (:predicates (at ?p - place) (has ?i - item) (open ?r - room) (lit ?r - room) (linked ?a ?b - room)
              (safe) (clean ?r - room) (connected ?a ?b - room) (dark ?r - room) (marked ?p - place)
              (lonely ?r - room) (unlit-ok ?r - room))
 (:functions (total-cost) - number)
 (:derived (lonely ?r - room) (not (connected hall ?r)))
 (:derived (unlit-ok ?r - room) (imply (connected hall ?r) (lit ?r)))
 (:derived (connected ?a ?b - room) (or (linked ?a ?b) (exists (?m - room) (and (linked ?a ?m) (connected ?m ?b)))))
 (:derived (dark ?r - room) (not (lit ?r)))
 (:action go :parameters (?from ?to - room)
  :precondition (and (at ?from) (connected ?from ?to) (not (= ?from ?to)) (open ?to))
  :effect (and (not (at ?from)) (at ?to) (increase (total-cost) 2)))
 (:action take :parameters (?i - item ?r - room)
  :precondition (and (at ?r) (imply (dark ?r) (safe)))
  :effect (has ?i))
 (:action light :parameters (?r - room)
  :precondition (at ?r)
  :effect (and (lit ?r) (forall (?x - room) (when (linked ?r ?x) (lit ?x)))))
 (:action sweep :parameters ()
  :precondition (forall (?r - room) (or (lit ?r) (has spanner)))
  :effect (forall (?r - room) (clean ?r)))
 (:action toggle :parameters (?r - room)
  :effect (and (when (open ?r) (not (open ?r))) (when (not (open ?r)) (open ?r))))
 (:action relabel :parameters (?p - (either room tool))
  :effect (and (not (marked ?p)) (marked ?p)))
 (:action lock :parameters (?r - room)
  :precondition (and (at ?r) (and (open ?r) (lit hall)))
  :effect (and (not (open ?r)) (forall (?x - room) (when (linked ?x ?r) (not (linked ?x ?r)))) (marked hall)))
 (:action unmark-hall :parameters () :effect (not (marked hall)))
 (:action stay :parameters (?r - room) :precondition (= hall ?r) :effect (safe))
)
"""
PROBLEM = """(define (problem one) (:domain lab)
 (:objects kitchen cellar attic annex - room probe - gadget)
 (:init (at hall) (linked hall kitchen) (linked kitchen cellar) (open kitchen) (open cellar) (= (total-cost) 0))
 (:goal (and (at cellar) (has probe) (clean attic)))
)
"""

#: plan -> None (valid) or the start of the error it must raise
CASES = {
    # light hall lights kitchen too (linked); take probe in the lit hall (not dark: imply holds);
    # go to kitchen, light it (lights cellar); go to cellar via the derived connected; attic is
    # neither lit nor linked, so sweep needs the spanner, taken first
    "valid": (["(light hall)", "(take probe hall)", "(take spanner hall)", "(go hall kitchen)",
               "(go kitchen cellar)", "(sweep)"], None),
    "names in any case": (["(LIGHT Hall)", "(Take probe hall)", "(take SPANNER hall)", "(go hall kitchen)",
                           "(go kitchen cellar)", "(sweep)"], None),
    # hall -> cellar is connected only through kitchen (recursive derived predicate): allowed
    "derived recursion": (["(light hall)", "(take probe hall)", "(take spanner hall)", "(go hall cellar)",
                           "(sweep)"], None),
    # the hall starts dark (a derived negation): take needs (safe) there
    "dark at the start": (["(take probe hall)"],
                          "plan step 1 (take probe hall): precondition (imply (dark hall) (safe)) is false"),
    # dark hall: take needs (safe), which never holds
    "imply false": (["(go hall kitchen)", "(take probe kitchen)"],
                    "plan step 2 (take probe kitchen): precondition (imply (dark kitchen) (safe)) is false"),
    "equality": (["(go kitchen kitchen)"], "plan step 1 (go kitchen kitchen): precondition (at kitchen) is false"),
    "not equal": (["(toggle hall)", "(go hall hall)"],
                  "plan step 2 (go hall hall): precondition (connected hall hall) is false"),
    # attic is closed: go needs (open ?to); toggle opens it (the when on the old state)
    "closed room": (["(go hall attic)"], "plan step 1 (go hall attic): precondition (connected hall attic) is false"),
    # sweep without light or spanner: the forall-or precondition names no conjunct, the whole forall
    "forall precondition": (["(sweep)"], "plan step 1 (sweep): precondition (forall (?r - room) (or (lit ?r) "
                                         "(has spanner))) is false"),
    # the failing conjunct inside a nested and is the one named
    "nested and": (["(go hall kitchen)", "(lock kitchen)"],
                   "plan step 2 (lock kitchen): precondition (lit hall) is false"),
    # forall, not exists: the hall and kitchen are lit, the cellar is not and there is no spanner
    "forall over some rooms only": (["(light hall)", "(sweep)"], "plan step 2 (sweep): precondition (forall"),
    # equality with a constant on the left: holds for the hall only
    "equality with a constant": (["(stay hall)", "(stay kitchen)"],
                                 "plan step 2 (stay kitchen): precondition (= hall kitchen) is false"),
    "unknown action": (["(fly hall)"], "plan step 1 (fly hall): no action 'fly'"),
    "empty step": (["()"], "plan step 1 (): no action ''"),
    # upper case to the last letter: "(RELABEL ANNEX)" is the annex, not "anne"
    "upper-case name ending in x": (["(RELABEL ANNEX)", "(fly hall)"], "plan step 2 (fly hall): no action 'fly'"),
    "arity": (["(light hall kitchen)"], "plan step 1 (light hall kitchen): action 'light' takes 1 arguments, got 2"),
    "type": (["(light spanner)"], "plan step 1 (light spanner): 'spanner' is not an object of type 'room'"),
    "subtype is a tool but not a room": (["(go hall probe)"], "plan step 1 (go hall probe): 'probe' is not an object"),
    "goal unmet": (["(light hall)", "(take probe hall)"], "the plan (2 steps) does not reach the goal: (at cellar) is false"),
    "empty plan": ([], "the plan (0 steps) does not reach the goal: (at cellar) is false"),
}


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    folder = tmp_path_factory.mktemp("lab")
    (folder / "d.pddl").write_text(DOMAIN)
    (folder / "p.pddl").write_text(PROBLEM)
    return read_files(str(folder / "d.pddl"), str(folder / "p.pddl"))


@pytest.mark.parametrize("case", sorted(CASES))
def test_plans_are_judged_by_the_pddl_semantics(lab, case):
    plan, error = CASES[case]
    if error is None:
        check_plan(*lab, plan)
    else:
        with pytest.raises(PlanningError) as err:
            check_plan(*lab, plan)
        assert str(err.value).startswith(error), str(err.value)


def _state_after(lab, plan):
    checker = PlanChecker(*lab)
    state = checker.close(checker.init)
    for number, text in enumerate(plan, 1):
        b, pre, eff = checker._step(text, number)
        assert checker.holds(pre, state, b), text
        adds, dels = set(), set()
        checker.effects(eff, state, b, adds, dels)
        state = checker.close(frozenset((state - dels) | adds) - checker._derived_atoms(state))
    return checker, state


def test_conditional_effects_read_the_state_before_the_action(lab):
    """toggle's two whens both look at the old state: a closed room opens, an open one closes."""
    _c, state = _state_after(lab, ["(toggle attic)", "(toggle kitchen)"])
    assert ("open", "attic") in state and ("open", "kitchen") not in state


def test_delete_then_add_of_one_atom_keeps_it(lab):
    _c, state = _state_after(lab, ["(relabel kitchen)", "(relabel spanner)"])
    assert {("marked", "kitchen"), ("marked", "spanner")} <= state


def test_forall_when_effect_and_stratified_negation(lab):
    _c, state = _state_after(lab, ["(light hall)"])
    assert {("lit", "hall"), ("lit", "kitchen")} <= state and ("lit", "cellar") not in state
    assert ("dark", "cellar") in state and ("dark", "hall") not in state  # recomputed after the step
    assert ("connected", "hall", "cellar") in state and ("connected", "cellar", "hall") not in state


def test_deletes_inside_forall_and_constants_in_effects(lab):
    """lock closes the room, unlinks every room linked to it (a delete under forall / when) and marks
    the constant hall; the derived connected atoms through the lost link are gone after the step."""
    _c, state = _state_after(lab, ["(light hall)", "(go hall kitchen)", "(lock kitchen)"])
    assert ("open", "kitchen") not in state and ("linked", "hall", "kitchen") not in state
    assert ("linked", "kitchen", "cellar") in state and ("marked", "hall") in state
    assert ("connected", "hall", "cellar") not in state and ("connected", "kitchen", "cellar") in state


def test_derived_predicates_over_negation_wait_for_their_stratum(lab):
    """lonely (a negation of the recursive connected) and unlit-ok (connected in an imply's antecedent)
    come first in the file: computed before connected's fixpoint they would hold for every room."""
    checker = PlanChecker(*lab)
    state = checker.close(checker.init)
    assert {r for (p, *a) in state if p == "lonely" for r in a} == {"annex", "attic", "hall"}
    assert {r for (p, *a) in state if p == "unlit-ok" for r in a} == {"annex", "attic", "hall"}
    assert checker.strata["lonely"] == checker.strata["unlit-ok"] == checker.strata["connected"] + 1


def test_derived_predicates_that_are_not_stratified_are_refused(tmp_path):
    (tmp_path / "d.pddl").write_text("(define (domain loop) (:requirements :derived-predicates)\n"
                                     " (:predicates (p) (q))\n (:derived (p) (not (q)))\n (:derived (q) (p))\n"
                                     " (:action a :parameters () :precondition (p) :effect (and)))\n")
    (tmp_path / "p.pddl").write_text("(define (problem l) (:domain loop) (:init) (:goal (p)))\n")
    with pytest.raises(PlanningError) as err:
        PlanChecker(*read_files(str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl")))
    assert str(err.value) == f"{tmp_path / 'd.pddl'}: the derived predicates are not stratified"


def test_a_delete_of_an_atom_with_a_constant(lab):
    _c, state = _state_after(lab, ["(relabel hall)", "(unmark-hall)", "(relabel kitchen)"])
    assert ("marked", "hall") not in state and ("marked", "kitchen") in state


def test_either_types_and_the_type_hierarchy(lab):
    checker = PlanChecker(*lab)
    assert checker.of_type("room") == ["annex", "attic", "cellar", "hall", "kitchen"]
    assert checker.of_type("tool") == ["probe", "spanner"]
    assert checker.of_type("item") == ["probe", "spanner"] and checker.of_type("gadget") == ["probe"]
    assert checker.of_type("either:room,gadget") == ["annex", "attic", "cellar", "hall", "kitchen", "probe"]
    assert set(checker.of_type("object")) == {"annex", "attic", "cellar", "hall", "kitchen", "probe", "spanner"}


def test_an_object_of_an_either_type_is_of_each_of_its_types(tmp_path):
    (tmp_path / "d.pddl").write_text(DOMAIN)
    (tmp_path / "p.pddl").write_text(PROBLEM.replace("probe - gadget", "probe - gadget closet - (either room tool)"))
    checker = PlanChecker(*read_files(str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl")))
    assert "closet" in checker.of_type("room") and "closet" in checker.of_type("item")
    assert "closet" not in checker.of_type("gadget") and "closet" in checker.of_type("object")
    checker.check(["(light hall)", "(take probe hall)", "(take spanner hall)", "(go hall kitchen)",
                   "(go kitchen cellar)", "(sweep)"])
