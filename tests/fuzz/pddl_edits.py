"""Structured edits of a PDDL domain and problem whose outcome is known in advance.

The fuzz suite's token-level mutations (``strategies._mutate_tokens``) almost always break the parse,
so they exercise the reader and rarely a planner. The edits here work on the s-expression tree and
say what ``vkc-up solve`` must answer:

* **solvable** (exit 0, ``solved``): a goal conjunct dropped (the old plan still reaches the rest),
  a problem object renamed everywhere, the init facts and the predicate declarations shuffled, comments and
  blank lines inserted, the problem written in upper case (names are case-insensitive);
* **unsolvable** (exit 1, ``unsolvable``): a goal atom of a new predicate no action adds;
* **bad input** (exit 2): a goal naming an undeclared predicate, an init fact naming an undeclared
  object, a problem naming another domain, a missing closing parenthesis, a durative action, numeric
  fluents, an unknown requirement.

The tree is read by a dozen lines here, not by :mod:`vkc_up.planners.pddl_text` (the code under test).
"""

from __future__ import annotations

import random
import re

_TOKEN = re.compile(r";[^\n]*|\(|\)|[^\s()]+")

#: edit name -> (exit codes, statuses) it must give; None: no status (exit 2)
EXPECT = {
    "none": ((0,), ("solved",)),
    "drop_goal": ((0,), ("solved",)),
    "rename_object": ((0,), ("solved",)),
    "shuffle": ((0,), ("solved",)),
    "comments": ((0,), ("solved",)),
    "upper_case": ((0,), ("solved",)),
    "unreachable_goal": ((1,), ("unsolvable",)),
    "undefined_predicate": ((2,), None),
    "undefined_object": ((2,), None),
    "other_domain": ((2,), None),
    "unbalanced": ((2,), None),
    "durative_action": ((2,), None),
    "numeric_fluent": ((2,), None),
    "unknown_requirement": ((2,), None),
}
SOLVABLE = [k for k, (codes, _) in EXPECT.items() if codes == (0,)]
BAD = [k for k, (codes, _) in EXPECT.items() if codes == (2,)]


def parse(text: str) -> list:
    """The one top-level form of ``text`` as nested lists of lower-case-preserving strings."""
    stack: list[list] = [[]]
    for tok in _TOKEN.findall(text):
        if tok.startswith(";"):
            continue
        if tok == "(":
            stack.append([])
        elif tok == ")":
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(tok)
    assert len(stack) == 1 and len(stack[0]) == 1, "the samples are one balanced form"
    return stack[0][0]


def unparse(form, indent: int = 0) -> str:
    if isinstance(form, str):
        return form
    if all(isinstance(x, str) for x in form):
        return "(" + " ".join(form) + ")"
    pad = "\n" + " " * (indent + 1)
    return "(" + pad.join(unparse(x, indent + 1) for x in form) + ")"


def section(form: list, key: str) -> list | None:
    """The ``(:key ...)`` child of a define form."""
    return next((x for x in form if isinstance(x, list) and x and x[0].lower() == key), None)


def _goal_conjuncts(problem: list) -> list:
    goal = section(problem, ":goal")
    body = goal[1]
    if isinstance(body, list) and body and body[0].lower() == "and":
        return body
    goal[1] = ["and", body]
    return goal[1]


def _rename(form, old: str, new: str):
    if isinstance(form, str):
        return new if form == old else form
    return [_rename(x, old, new) for x in form]


def _problem_objects(problem: list) -> list[str]:
    items = (section(problem, ":objects") or [":objects"])[1:]
    return [x for i, x in enumerate(items) if x != "-" and (i == 0 or items[i - 1] != "-")]


def _drop_goal(dom, prob, rnd):
    conj = _goal_conjuncts(prob)
    if len(conj) > 2:
        del conj[rnd.randrange(1, len(conj))]
    return dom, prob


def _rename_object(dom, prob, rnd):
    objs = _problem_objects(prob)
    if objs:
        old = rnd.choice(objs)
        prob = _rename(prob, old, f"fz-{old}")
    return dom, prob


def _shuffle(dom, prob, rnd):
    for sec in (section(prob, ":init"), section(dom, ":predicates")):
        if sec is not None:
            body = sec[1:]
            rnd.shuffle(body)
            sec[1:] = body
    return dom, prob


def _unreachable_goal(dom, prob, rnd):
    section(dom, ":predicates").append(["fz-never"])
    _goal_conjuncts(prob).append(["fz-never"])
    return dom, prob


def _undefined_predicate(dom, prob, rnd):
    _goal_conjuncts(prob).append(["fz-undeclared"])
    return dom, prob


def _undefined_object(dom, prob, rnd):
    sec = section(prob, ":init")
    fact = next(x for x in sec[1:] if isinstance(x, list) and len(x) >= 2 and x[0] != "=")
    sec.append([fact[0], "fz-nobody", *fact[2:]])
    return dom, prob


def _other_domain(dom, prob, rnd):
    section(prob, ":domain")[1] = "fz-other-domain"
    return dom, prob


def _durative_action(dom, prob, rnd):
    dom.append([":durative-action", "fz-wait", ":parameters", [], ":duration", ["=", "?duration", "1"],
                ":condition", ["and"], ":effect", ["and"]])
    return dom, prob


def _requirements(dom) -> list:
    req = section(dom, ":requirements")
    if req is None:
        req = [":requirements"]
        dom.insert(2, req)
    return req


def _numeric_fluent(dom, prob, rnd):
    dom.insert(2, [":functions", ["fz-fuel"]])
    _requirements(dom).append(":numeric-fluents")
    return dom, prob


def _unknown_requirement(dom, prob, rnd):
    _requirements(dom).append(":fz-teleportation")
    return dom, prob


def _comments(dtext, ptext, rnd):
    lines = ptext.split("\n")
    at = rnd.randrange(len(lines) + 1)
    ptext = "\n".join(lines[:at] + ["; a comment the reader must skip", "", "   "] + lines[at:])
    return "; domain comment\n" + dtext, ptext


#: edit -> a change of the trees (domain, problem, rng) or of the texts
TREE_EDITS = {"none": lambda d, p, r: (d, p), "drop_goal": _drop_goal, "rename_object": _rename_object,
              "shuffle": _shuffle, "unreachable_goal": _unreachable_goal,
              "undefined_predicate": _undefined_predicate, "undefined_object": _undefined_object,
              "other_domain": _other_domain, "durative_action": _durative_action,
              "numeric_fluent": _numeric_fluent, "unknown_requirement": _unknown_requirement}
TEXT_EDITS = {"comments": _comments, "upper_case": lambda d, p, r: (d, p.upper()),
              "unbalanced": lambda d, p, r: (d, p[: p.rindex(")")])}


def edit(name: str, domain_text: str, problem_text: str, rnd: random.Random) -> tuple[str, str]:
    """Apply edit ``name`` (a key of :data:`EXPECT`) to the domain and problem text."""
    dom, prob = parse(domain_text), parse(problem_text)
    if name in TREE_EDITS:
        dom, prob = TREE_EDITS[name](dom, prob, rnd)
    dtext, ptext = unparse(dom), unparse(prob)
    if name in TEXT_EDITS:
        dtext, ptext = TEXT_EDITS[name](dtext, ptext, rnd)
    return dtext, ptext
