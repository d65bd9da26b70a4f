"""Fast Downward's translator as the reference grounder.

Fast Downward's translator (shipped with up-fast-downward) runs on the PDDL that UP's ``PDDLWriter``
writes. Slower than the lifted grounder (it writes and parses PDDL); kept as the reference the tests
compare the lifted grounder against, and selectable with ``grounder=fd``.
"""

from __future__ import annotations

import io
import sys
from typing import Any, Callable

from vkc_up.planners.strips import CondEffect, GroundAction, GroundTask
from vkc_up.planners.up_reader import LiftedTask

def fd_translator(domain_lines, problem_lines, step: Callable[[Any], Any]) -> tuple[Any, Any]:
    """Fast Downward's translator in this process: parse and normalise the texts, then ``step(task)``.

    The translator reports its progress on stdout; it is kept off ours for the whole call.

    Args:
        domain_lines / problem_lines: the PDDL texts as iterables of lines.
        step: what to do with the normalised ``pddl.Task`` (explore it, translate it to SAS, ...).

    Returns:
        ``(task, step(task))``.

    Raises:
        fast_downward.translate.pddl_parser.ParseError (or SystemExit from the translator's own input
        checks); callers name the file.
    """
    from fast_downward.translate.normalize import normalize
    from fast_downward.translate.options import set_options
    from fast_downward.translate.pddl_parser import lisp_parser, parsing_functions

    saved = sys.stdout
    sys.stdout = io.StringIO()
    try:
        set_options(["domain.pddl", "problem.pddl"])
        task = parsing_functions.parse_task(lisp_parser.parse_nested_list(domain_lines),
                                            lisp_parser.parse_nested_list(problem_lines))
        normalize(task)
        result = step(task)
    finally:
        sys.stdout = saved
    return task, result


def fd_explore(domain_lines, problem_lines) -> tuple[Any, tuple]:
    """Fast Downward's front end in this process: parse, normalise, relaxed exploration.

    Returns:
        ``(task, explore_result)``: the normalised ``pddl.Task`` and ``instantiate.explore``'s tuple
        ``(relaxed_reachable, fluent_atoms, actions, goal_literals, axioms, parameters)``; errors as
        :func:`fd_translator`'s.
    """
    from fast_downward.translate.instantiate import explore

    return fd_translator(domain_lines, problem_lines, explore)


def fd_reachable_actions(problem) -> tuple[Any, list, Any]:
    """Run Fast Downward's translator (normalize + relaxed exploration) on a UP problem.

    Returns ``(writer, propositional_actions, explore_result)``; the actions' names are in the
    PDDL writer's namespace (``writer.get_item_named`` maps them back).
    """
    import unified_planning as up

    writer = up.io.PDDLWriter(problem)
    _, result = fd_explore(writer.get_domain().split("\n"), writer.get_problem().split("\n"))
    return writer, result[2], result


def ground_fd(lifted: LiftedTask) -> GroundTask:
    """Ground with Fast Downward's translator; the result is expressed in our own names."""
    writer, fd_actions, result = fd_reachable_actions(lifted.problem)
    schema_by_name = {s.name: i for i, s in enumerate(lifted.schemas)}

    def item(name):
        return writer.get_item_named(name).name

    atom_index: dict[tuple[str, tuple], int] = {}
    atoms: list[str] = []

    def idx(fd_atom) -> int:
        key = (item(fd_atom.predicate), tuple(item(a) for a in fd_atom.args))
        if key not in atom_index:
            atom_index[key] = len(atoms)
            atoms.append(f"({key[0]}{''.join(' ' + a for a in key[1])})")
        return atom_index[key]

    for fact in sorted(result[1], key=str):
        idx(fact)
    actions = []
    for act in fd_actions:
        parts = act.name.strip("()").split()
        schema = schema_by_name[item(parts[0])]
        args = tuple(item(a) for a in parts[1:])
        pre = tuple(idx(lit) for lit in act.precondition if not lit.negated)
        neg = tuple(idx(lit) for lit in act.precondition if lit.negated)
        add, delete, cond = [], [], []
        for conds, atom in act.add_effects:
            if conds:
                cond.append(CondEffect(tuple(idx(c) for c in conds if not c.negated),
                                       tuple(idx(c) for c in conds if c.negated), (idx(atom),), ()))
            else:
                add.append(idx(atom))
        for conds, atom in act.del_effects:
            if conds:
                cond.append(CondEffect(tuple(idx(c) for c in conds if not c.negated),
                                       tuple(idx(c) for c in conds if c.negated), (), (idx(atom),)))
            else:
                delete.append(idx(atom))
        actions.append(GroundAction(schema, args, lifted.schemas[schema].name, pre, neg, tuple(add),
                                    tuple(delete), tuple(cond)))
    init = {atom_index[(p, a)] for p in lifted.fluent_preds for a in lifted.init.get(p, ())
            if (p, a) in atom_index}
    goal = result[3]
    reachable = result[0] and goal is not None
    goal_pos = tuple(idx(g) for g in (goal or []) if not g.negated)
    goal_neg = tuple(idx(g) for g in (goal or []) if g.negated)
    return GroundTask(atoms, init, goal_pos, goal_neg, actions, reachable,
                      {"grounder": "fd", "ground_actions": len(actions), "atoms": len(atoms)})
