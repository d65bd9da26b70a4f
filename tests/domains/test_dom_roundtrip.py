"""Round trip: export -> Fast Downward run directly on the files -> plan validated against the UP problem;
and UP's PDDLReader re-reads the exports to an equivalent problem."""

import re
import subprocess

import pytest
from unified_planning.io import PDDLReader

from vkc_up.domains import build_problem
from vkc_up.scene.generators import arena, rearrange
from vkc_up.domains.pddl_export import DOMAIN_FILE, PROBLEM_FILE, pddl_texts
from vkc_up.planners.fast_downward import driver_command
from vkc_up.planners.validate import validate_plan

def export_pddl(problem, folder):
    """UP's ``PDDLWriter`` texts of ``problem`` as ``domain.pddl`` and ``problem.pddl`` in ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = folder / DOMAIN_FILE, folder / PROBLEM_FILE
    for path, text in zip(paths, pddl_texts(problem)):
        path.write_text(text)
    return paths


CASES = [(rearrange(6, seed=2), "vkc"), (rearrange(4, seed=1), "conventional"), (arena(), "vkc"),
         (arena(), "conventional")]


def _conjuncts(exprs):
    out = set()
    for e in exprs:
        out |= _conjuncts(e.args) if e.is_and() else {str(e).lower()}
    return out


def _true_atoms(problem):
    return {str(k).lower() for k, v in problem.initial_values.items() if v.bool_constant_value()}


@pytest.mark.parametrize("task, encoding", CASES, ids=[f"{t.name}-{e}" for t, e in CASES])
def test_export_fast_downward_on_files_validate(task, encoding, tmp_path):
    problem = build_problem(task, encoding)
    domain_file, problem_file = export_pddl(problem, tmp_path / "out")
    plan_file = tmp_path / "plan.txt"
    proc = subprocess.run(
        driver_command() + ["--plan-file", str(plan_file), "--sas-file", str(tmp_path / "output.sas"),
                            str(domain_file), str(problem_file),
                            "--search", "lazy_greedy([ff()], preferred=[ff()])"],
        capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    text = plan_file.read_text()
    assert text.strip(), "Fast Downward wrote an empty plan"
    # FD lower-cases names; ours are lower-case already, so the plan parses against the original problem
    up_plan = PDDLReader().parse_plan_string(problem, text)
    assert len(up_plan.actions) > 0
    assert validate_plan(problem, up_plan) > 0


@pytest.mark.parametrize("task, encoding", CASES, ids=[f"{t.name}-{e}" for t, e in CASES])
def test_pddl_reader_rereads_an_equivalent_problem(task, encoding, tmp_path):
    problem = build_problem(task, encoding)
    domain_file, problem_file = export_pddl(problem, tmp_path)
    again = PDDLReader().parse_problem(str(domain_file), str(problem_file))
    assert {a.name for a in again.actions} == {a.name for a in problem.actions}
    for a in problem.actions:
        b = again.action(a.name)
        assert [p.type.name for p in b.parameters] == [p.type.name for p in a.parameters]
        # the writer may rename parameters (``to`` -> ``to_0``): compare with a's names put back
        rename = {pb.name.lower(): pa.name.lower() for pa, pb in zip(a.parameters, b.parameters)}

        def back(text):
            return re.sub(r"[A-Za-z_][A-Za-z0-9_\-]*", lambda m: rename.get(m.group(0), m.group(0)), text)

        assert {back(c) for c in _conjuncts(b.preconditions)} == _conjuncts(a.preconditions)
        assert {back(str(e).lower()) for e in b.effects} == {str(e).lower() for e in a.effects}
    assert {f.name.lower() for f in again.fluents} == {f.name.lower() for f in problem.fluents}
    assert {o.name for o in again.all_objects} == {o.name for o in problem.all_objects}
    assert _true_atoms(again) == _true_atoms(problem)
    assert _conjuncts(again.goals) == _conjuncts(problem.goals)
