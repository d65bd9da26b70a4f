"""The two encodings describe the same physical task.

For m = 1..8 objects and several seeds both encodings solve, every plan passes UP's validator (inside
``solve``), the VKC plan is never longer than the conventional one, and simulating each plan's effects
from the initial state (UP's sequential simulator, or a hand replay of the object effects checked
against it) reaches the same object configuration.
"""

import pytest
from unified_planning.engines.sequential_simulator import UPSequentialSimulator

from vkc_up.domains import build_problem
from vkc_up.scene.generators import arena, door, drawer, rearrange
from vkc_up.planners import solve
from vkc_up.scene import TaskSpec


def configuration(problem, up_plan=None) -> dict[str, str]:
    """``{object: state}`` after applying ``up_plan`` (initial state if None); ``held`` if carried."""
    sim = UPSequentialSimulator(problem)
    state = sim.get_initial_state()
    for ai in (up_plan.actions if up_plan is not None else []):
        assert sim.is_applicable(state, ai), ai
        state = sim.apply(state, ai)
    conf = problem.fluent("objConf")
    objs = list(problem.objects(conf.signature[0].type))
    states = list(problem.objects(conf.signature[1].type))
    out = {}
    for o in objs:
        at = [s.name for s in states if state.get_value(conf(o, s)).bool_constant_value()]
        assert len(at) <= 1, (o, at)
        out[o.name] = at[0] if at else "held"
    return out


def replay(plan: list[str], initial: dict[str, str]) -> dict[str, str]:
    """``{object: state}`` after a plan, replaying the object effects of its actions by hand (cheaper than
    a simulator; UP's validator has already checked every precondition and the goal)."""
    conf = dict(initial)
    for action in plan:
        verb, *args = action.strip("()").split()
        if verb in ("pick-vkc", "pick"):
            assert conf[args[0]] == args[1], action
            conf[args[0]] = "held"
        elif verb in ("place-vkc", "place"):
            assert conf[args[0]] == "held", action
            conf[args[0]] = args[1]
        elif verb in ("open", "close"):
            assert conf[args[0]] == args[1], action
            conf[args[0]] = args[2]
        else:
            assert verb in ("move", "goto-vkc"), action
    return conf


def both(task: TaskSpec, planner="fd"):
    pv, pc = build_problem(task, "vkc"), build_problem(task, "conventional")
    return (pv, solve(pv, planner, domain="vkc")), (pc, solve(pc, planner, domain="conventional"))


@pytest.mark.parametrize("m", range(1, 9))
def test_rearrange_encodings_agree(m):
    for seed in (0, 1):
        task = rearrange(m, seed=seed)
        (pv, rv), (pc, rc) = both(task)
        assert rv.status == rc.status == "solved", (m, seed, rv.message, rc.message)
        if seed == 0:  # the simulator agrees with the hand replay (checked once per m: it is slow)
            assert configuration(pv) == configuration(pc) == dict(task.initial)
            assert configuration(pv, rv.up_plan) == replay(rv.plan, task.initial)
        final_v, final_c = replay(rv.plan, task.initial), replay(rc.plan, task.initial)
        assert final_v == final_c
        for obj, table in task.goal.items():
            assert final_v[obj] == table
        assert len(rv.plan) <= len(rc.plan), (m, seed)
        # the VKC plan moves each misplaced object with one pick and one place, no base actions
        assert all(a.split()[0] in ("(pick-vkc", "(place-vkc") for a in rv.plan)


#: The verbs of each encoding's plan, derived from the task rather than from a planner run. Opening
#: the one articulated object takes a pick-vkc and a place-vkc on the VKC (a place needs the chain to
#: carry the object) and, conventionally, a move to its base pose and an open (open needs the base
#: there): two actions either way, so the encodings tie. The arena's VKC plan is the authors' ten
#: pick / place actions; conventionally each of its pick, place, open and close also needs the base
#: moved to that place's pose first, so that plan is strictly longer.
SINGLE_JOINT_PLANS = {"drawer": (drawer, ["pick-vkc", "place-vkc"], ["move", "open"]),
                      "door": (door, ["pick-vkc", "place-vkc"], ["move", "open"])}


def _verbs(plan: list[str]) -> list[str]:
    return [a.strip("()").split()[0] for a in plan]


@pytest.mark.parametrize("name", sorted(SINGLE_JOINT_PLANS))
def test_opening_one_object_takes_two_actions_in_both_encodings(name):
    make, vkc_verbs, conventional_verbs = SINGLE_JOINT_PLANS[name]
    (pv, rv), (pc, rc) = both(make())
    assert rv.status == rc.status == "solved"
    assert configuration(pv, rv.up_plan) == configuration(pc, rc.up_plan)
    assert _verbs(rv.plan) == vkc_verbs and _verbs(rc.plan) == conventional_verbs, (rv.plan, rc.plan)


def test_arena_vkc_plan_is_the_authors_ten_actions_and_shorter_than_the_conventional():
    (pv, rv), (pc, rc) = both(arena())
    assert rv.status == rc.status == "solved"
    assert configuration(pv, rv.up_plan) == configuration(pc, rc.up_plan)
    assert len(rv.plan) == 10 and set(_verbs(rv.plan)) == {"pick-vkc", "place-vkc"}
    manipulations = [v for v in _verbs(rc.plan) if v != "move"]
    assert len(manipulations) == len(rv.plan) - 2  # the cabinet's pick + place are one open / close
    assert len(rc.plan) > len(rv.plan)


def test_swap_on_two_tables_is_unsolvable_in_both_encodings():
    d = rearrange(2, seed=0).to_dict()
    d["places"] = d["places"][:2]
    d["initial"] = {"ball_1": "table_1", "ball_2": "table_2"}
    d["goal"] = {"ball_1": "table_2", "ball_2": "table_1"}
    task = TaskSpec.from_dict(d)
    (_, rv), (_, rc) = both(task)
    assert rv.status == "unsolvable" and rc.status == "unsolvable"
    assert rv.plan == [] and rv.message
