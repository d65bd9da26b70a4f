"""The plan check guards every route: a planner that returns a corrupted plan gives status ``error``.

The planners here are real (Fast Downward's search binary, LAPKT's worker, up-fast-downward); only the
plan they return is corrupted on its way back -- the first step dropped, so the second step's
precondition fails -- exactly as a planner bug or a misreading of the files would. The result must be
``error``, exit 1 on the CLI, with the failing step named; a route that skipped its check would return
``solved`` and fail these tests.
"""

import json
import re

import pytest

from vkc_up.cli import main
from vkc_up.domains.export_samples import PDDL_DIR

SAMPLE = PDDL_DIR / "vkc" / "rearrange_m2_s0"


def _sample_files():
    files = (SAMPLE / "domain.pddl", SAMPLE / "problem.pddl")
    assert all(f.is_file() for f in files), files
    return [str(f) for f in files]


@pytest.fixture
def fd_drops_first_step(monkeypatch):
    """Fast Downward's search writes its plan file; the first action is removed from it before vkc_up
    reads it."""
    from vkc_up.planners import fd_direct

    run = fd_direct.run_search

    def corrupting(cmd, sas, folder, remaining):
        out = run(cmd, sas, folder, remaining)
        from pathlib import Path

        for plan in Path(folder).glob("plan*"):
            lines = plan.read_text().splitlines()
            plan.write_text("\n".join(lines[1:]) + "\n")
        return out

    monkeypatch.setattr(fd_direct, "run_search", corrupting)


@pytest.fixture
def lapkt_drops_first_step(monkeypatch):
    """LAPKT's plan, mapped back to action strings of the files, loses its first action."""
    from vkc_up.planners import fd_ground

    strings = fd_ground.plan_strings
    monkeypatch.setattr(fd_ground, "plan_strings", lambda actions: strings(actions)[1:])


@pytest.fixture
def up_drops_first_step(monkeypatch):
    """The plans of the UP route lose their first action: up-fast-downward's plan as UP reads it from
    Fast Downward's plan file, and the width search's plan mapped back to the user's problem."""
    from unified_planning.engines.pddl_planner import PDDLPlanner
    from unified_planning.plans import SequentialPlan

    from vkc_up.planners import width_search

    def drop(plan):
        return SequentialPlan(plan.actions[1:], plan.environment)

    read = PDDLPlanner._plan_from_file
    monkeypatch.setattr(PDDLPlanner, "_plan_from_file", lambda self, *a, **k: drop(read(self, *a, **k)))
    mapped = width_search.plan_in_original
    monkeypatch.setattr(width_search, "plan_in_original", lambda *a: drop(mapped(*a)))


STEP_ONE_FAILS = r"plan step 1 \(place-vkc ball_\w+ table_\w+ vkc\): precondition .* is false"


@pytest.mark.parametrize("planner", ["fd", "bfws"])
def test_solve_files_reports_a_corrupted_plan_as_error_naming_the_step(planner, fd_drops_first_step,
                                                                      lapkt_drops_first_step):
    from vkc_up.planners import solve_files

    res = solve_files(*_sample_files(), planner, timeout_s=60)
    assert res.status == "error", (res.status, res.plan)
    assert not res.solved
    assert res.message.startswith("the plan fails the independent check")
    assert re.search(STEP_ONE_FAILS, res.message), res.message


@pytest.mark.parametrize("planner", ["fd", "bfws"])
def test_vkc_up_solve_exits_1_with_status_error_naming_the_step(planner, fd_drops_first_step,
                                                                lapkt_drops_first_step, capsys):
    code = main(["solve", *_sample_files(), "--planner", planner, "--json"])
    data = json.loads(capsys.readouterr().out)
    assert (code, data["status"]) == (1, "error")
    assert re.search(STEP_ONE_FAILS, data["message"]), data["message"]


@pytest.mark.parametrize("planner", ["fd", "bfws"])
def test_vkc_up_plan_exits_1_with_status_error_naming_the_step(planner, fd_drops_first_step,
                                                               lapkt_drops_first_step, capsys):
    code = main(["plan", "--task", "rearrange", "--objects", "2", "--planner", planner, "--json"])
    data = json.loads(capsys.readouterr().out)
    assert (code, data["status"]) == (1, "error")
    assert re.search(STEP_ONE_FAILS, data["message"]), data["message"]
    text_code = main(["plan", "--task", "rearrange", "--objects", "2", "--planner", planner])
    out = capsys.readouterr().out
    assert text_code == 1 and ": error" in out.splitlines()[0] and "plan step 1 (place-vkc" in out


UP_STEP_FAILS = r"step 1 \(place-vkc ball_\w+ table_\w+ vkc\): precondition carry\(ball_\w+, vkc\) does not hold"


@pytest.mark.parametrize("planner", ["fd", "bfws", "iws:grounder=fd"])
def test_the_up_route_reports_a_corrupted_plan_as_error_naming_the_step(planner, up_drops_first_step):
    import vkc_up

    res = vkc_up.plan("rearrange", objects=2, seed=0, planner=planner, timeout_s=60)
    assert res.status == "error", (res.status, res.plan)
    assert re.search(UP_STEP_FAILS, res.message), res.message


def test_vkc_up_plan_on_the_up_route_exits_1_naming_the_step(up_drops_first_step, capsys):
    """A width-search string with ``grounder=`` takes the UP route on the CLI."""
    code = main(["plan", "--task", "rearrange", "--objects", "2", "--planner", "bfws:grounder=lifted", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert (code, data["status"]) == (1, "error")
    assert re.search(UP_STEP_FAILS, data["message"]), data["message"]
