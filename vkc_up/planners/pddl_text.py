"""Reading PDDL files into s-expressions that remember their line, and the checks that name file and line.

Fast Downward's translator reports bad input without a line number (and sometimes with a Python
traceback), so every file a user brings goes through this reader first:

- the file must exist, be at most :data:`MAX_BYTES` long (Fast Downward's translator needs about a
  hundred times a file's size in memory; hand-written domains and problems are kilobytes) and be UTF-8;
- parentheses must balance: an unclosed ``(`` is named by the line it opens on;
- :func:`check_pair` checks what the translator would reject, or worse accept silently: a problem whose
  ``(:domain ...)`` names another domain, undefined predicates, types and objects, wrong arities, and
  the constructs vkc_up does not plan with (numeric fluents, durative actions, ...), each with its line.

Names are case-insensitive in PDDL: every symbol is lower-cased here, as Fast Downward does.
The trees (:class:`SList` of ``str`` and :class:`SList`) are also what the independent plan checker
(:mod:`vkc_up.planners.pddl_check`) simulates plans on.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from vkc_up import input_files
from vkc_up.errors import PlanningError

MAX_BYTES = input_files.MAX_PDDL_BYTES
#: deepest nesting of parentheses read: the checks, the plan simulator and Fast Downward's translator
#: walk the forms recursively, and real domains stay within a few tens of levels.
MAX_DEPTH = 100

#: Requirements and sections that ask for what no vkc_up planner does.
UNSUPPORTED_REQUIREMENTS = {
    ":numeric-fluents": "numeric fluents", ":fluents": "numeric fluents",
    ":durative-actions": "durative actions", ":duration-inequalities": "durative actions",
    ":continuous-effects": "continuous effects", ":timed-initial-literals": "timed initial literals",
    ":preferences": "preferences", ":constraints": "trajectory constraints",
}
#: The requirements Fast Downward's translator accepts (it refuses any other).
KNOWN_REQUIREMENTS = (":strips", ":adl", ":typing", ":negation", ":equality", ":negative-preconditions",
                      ":disjunctive-preconditions", ":existential-preconditions", ":universal-preconditions",
                      ":quantified-preconditions", ":conditional-effects", ":derived-predicates",
                      ":action-costs")
UNSUPPORTED_SECTIONS = {
    ":durative-action": "durative actions", ":process": "processes", ":event": "events",
    ":constraints": "trajectory constraints",
}
NUMERIC_CONDITIONS = ("<", ">", "<=", ">=")
NUMERIC_EFFECTS = ("increase", "decrease", "assign", "scale-up", "scale-down")
CONNECTIVES = {"and", "or", "not", "imply", "exists", "forall", "when", "="}


class SList(list):
    """A parenthesised list of the file; ``line`` is the line its ``(`` is on."""

    line: int = 0


@dataclass
class PddlFile:
    """One parsed file: its path (as given), the top form and the text's line count."""

    path: str
    tree: SList
    lines: int


@dataclass
class Domain:
    """The parts of a domain file the checks and the plan checker need (names lower-cased)."""

    file: PddlFile
    name: str
    requirements: list[str]
    types: dict[str, str]  # type -> its parent type ("object" at the top)
    constants: dict[str, str]  # constant -> type
    predicates: dict[str, int]  # predicate -> arity
    functions: set[str]
    derived: list[SList]
    actions: dict[str, SList]
    type_uses: list[tuple[str, int]] = field(default_factory=list)  # (type, line) in :predicates etc.


@dataclass
class Problem:
    """The parts of a problem file (names lower-cased)."""

    file: PddlFile
    name: str
    domain_name: str
    objects: dict[str, str]
    init: list[SList]
    goal: SList | None
    sections: dict[str, SList] = field(default_factory=dict)


def _where(path: str, line: int) -> str:
    return f"{path}:{line}"


def read_text(path: str, label: str) -> str:
    """The text of a PDDL file, refusing missing, special, oversized and non-UTF-8 files (one-line
    errors; :mod:`vkc_up.input_files`)."""
    return input_files.read_text(path, label, MAX_BYTES, PlanningError)


def parse_sexpr(text: str, path: str) -> tuple[SList, int]:
    """The single top-level form of ``text`` and the number of lines; PlanningError on unbalanced input."""
    stack: list[SList] = []
    top: SList | None = None
    line = 1
    i, n = 0, len(text)
    while i < n:
        ch = text[i]
        if ch == "\n":
            line += 1
            i += 1
        elif ch.isspace():
            i += 1
        elif ch == ";":
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif ch == "(":
            if top is not None and not stack:
                raise PlanningError(f"{_where(path, line)}: text after the end of the definition that "
                                    f"closes on line {top.line}")
            if len(stack) >= MAX_DEPTH:
                raise PlanningError(f"{_where(path, line)}: parentheses nested deeper than {MAX_DEPTH} levels")
            node = SList()
            node.line = line
            stack.append(node)
            i += 1
        elif ch == ")":
            if not stack:
                raise PlanningError(f"{_where(path, line)}: unbalanced parentheses: this ')' closes "
                                    f"nothing")
            node = stack.pop()
            if stack:
                stack[-1].append(node)
            else:
                top = node
            i += 1
        else:
            j = i
            while j < n and not text[j].isspace() and text[j] not in "();":
                j += 1
            if not stack:
                # the text is not quoted: a file that is not PDDL at all (a path the user should not
                # have named) gets no line of it echoed
                col = i - (text.rfind("\n", 0, i) + 1) + 1
                raise PlanningError(f"{_where(path, line)}: text outside the (define ...) form at column {col}; "
                                    f"is this a PDDL file?")
            stack[-1].append(text[i:j].lower())
            i = j
    if stack:
        raise PlanningError(f"{_where(path, line)}: unbalanced parentheses: the '(' opened on line "
                            f"{stack[0].line if len(stack) == 1 else stack[-1].line} is not closed at "
                            f"the end of the file")
    if top is None:
        raise PlanningError(f"{_where(path, line)}: no (define ...) form in the file")
    return top, line


def read_file(path: str, label: str) -> PddlFile:
    """Read and parse one PDDL file (see :func:`read_text` and :func:`parse_sexpr`)."""
    tree, lines = parse_sexpr(read_text(path, label), path)
    if not tree or tree[0] != "define" or len(tree) < 2 or not isinstance(tree[1], SList) \
            or len(tree[1]) != 2 or tree[1][0] != label or not isinstance(tree[1][1], str):
        raise PlanningError(f"{_where(path, tree.line)}: expected (define ({label} NAME) ...)")
    return PddlFile(path, tree, lines)


def typed_list(items: list, path: str, line: int) -> list[tuple[str, str]]:
    """``a b - t c`` -> ``[(a, t), (b, t), (c, object)]``; an ``(either ...)`` type becomes ``either:t1,t2``."""
    out: list[tuple[str, str]] = []
    pending: list[str] = []
    i = 0
    while i < len(items):
        item = items[i]
        if item == "-":
            if i + 1 >= len(items):
                raise PlanningError(f"{_where(path, line)}: '-' without a type")
            kind = items[i + 1]
            if isinstance(kind, SList):
                if not kind or kind[0] != "either":
                    raise PlanningError(f"{_where(path, kind.line)}: a type is a name or (either ...)")
                kind = "either:" + ",".join(kind[1:])
            out += [(p, kind) for p in pending]
            pending = []
            i += 2
            continue
        if isinstance(item, SList):
            raise PlanningError(f"{_where(path, item.line)}: expected a name, found a list")
        pending.append(item)
        i += 1
    return out + [(p, "object") for p in pending]


def _sections(pf: PddlFile) -> dict[str, SList]:
    out: dict[str, SList] = {}
    for sec in pf.tree[2:]:
        if not isinstance(sec, SList) or not sec or not isinstance(sec[0], str):
            raise PlanningError(f"{_where(pf.path, getattr(sec, 'line', pf.tree.line))}: expected a "
                                f"(:section ...)")
        if sec[0] in (":action", ":derived"):
            continue
        if sec[0] in UNSUPPORTED_SECTIONS:
            raise PlanningError(f"{_where(pf.path, sec.line)}: {UNSUPPORTED_SECTIONS[sec[0]]} ({sec[0]}) "
                                f"are not supported")
        out[sec[0]] = sec
    return out


def _requirements(pf: PddlFile, secs: dict[str, SList]) -> list[str]:
    req = secs.get(":requirements")
    names = [r for r in (req[1:] if req is not None else []) if isinstance(r, str)]
    for r in names:
        if r in UNSUPPORTED_REQUIREMENTS:
            raise PlanningError(f"{_where(pf.path, req.line)}: {UNSUPPORTED_REQUIREMENTS[r]} ({r}) are "
                                f"not supported")
        if r not in KNOWN_REQUIREMENTS:
            raise PlanningError(f"{_where(pf.path, req.line)}: unknown requirement {r!r}; expected some of "
                                f"{' '.join(KNOWN_REQUIREMENTS)}")
    return names


def read_domain(path: str) -> Domain:
    """Parse a domain file into :class:`Domain` (no cross-file checks yet)."""
    pf = read_file(path, "domain")
    secs = _sections(pf)
    types: dict[str, str] = {}
    if ":types" in secs:
        for name, parent in typed_list(secs[":types"][1:], path, secs[":types"].line):
            types[name] = parent
        for parent in list(types.values()):
            if not parent.startswith("either:"):
                types.setdefault(parent, "object")  # a supertype used but not declared
    types.pop("object", None)
    preds: dict[str, int] = {}
    uses: list[tuple[str, int]] = []
    for decl in secs.get(":predicates", SList())[1:]:
        if not isinstance(decl, SList) or not decl or not isinstance(decl[0], str):
            raise PlanningError(f"{_where(path, secs[':predicates'].line)}: expected (PREDICATE ?x ...), "
                                f"found {unparse(decl)}")
        if decl:
            params = typed_list(decl[1:], path, decl.line)
            preds[decl[0]] = len(params)
            uses += [(t, decl.line) for _, t in params]
    funcs = {d[0] for d in secs.get(":functions", SList())[1:] if isinstance(d, SList) and d and isinstance(d[0], str)}
    derived, actions = [], {}
    for sec in pf.tree[2:]:
        if sec[0] == ":derived":
            if len(sec) != 3 or not isinstance(sec[1], SList) or not sec[1] or not isinstance(sec[1][0], str):
                raise PlanningError(f"{_where(path, sec.line)}: expected (:derived (PREDICATE ...) CONDITION)")
            derived.append(sec)
            preds.setdefault(sec[1][0], len(typed_list(sec[1][1:], path, sec.line)))
        elif sec[0] == ":action":
            if len(sec) < 2 or not isinstance(sec[1], str):
                raise PlanningError(f"{_where(path, sec.line)}: an action needs a name")
            actions[sec[1]] = sec
    constants = dict(typed_list(secs[":constants"][1:], path, secs[":constants"].line)) \
        if ":constants" in secs else {}
    return Domain(pf, pf.tree[1][1], _requirements(pf, secs), types, constants, preds, funcs, derived,
                  actions, uses)


def read_problem(path: str) -> Problem:
    """Parse a problem file into :class:`Problem` (``:requirements`` in it are allowed)."""
    pf = read_file(path, "problem")
    secs = _sections(pf)
    _requirements(pf, secs)
    dom = secs.get(":domain")
    if dom is None or len(dom) != 2 or not isinstance(dom[1], str):
        raise PlanningError(f"{_where(path, dom.line if dom is not None else pf.tree.line)}: expected "
                            f"(:domain NAME)")
    objects = dict(typed_list(secs[":objects"][1:], path, secs[":objects"].line)) if ":objects" in secs else {}
    init = [x for x in secs.get(":init", SList())[1:]]
    goal = secs[":goal"][1] if ":goal" in secs and len(secs[":goal"]) == 2 else None
    if goal is None or goal == SList():
        raise PlanningError(f"{_where(path, secs[':goal'].line if ':goal' in secs else pf.tree.line)}: "
                            f"expected (:goal CONDITION)")
    return Problem(pf, pf.tree[1][1], dom[1], objects, init, goal, secs)


def unparse(node, binding: dict[str, str] | None = None) -> str:
    """PDDL text of ``node`` with the variables in ``binding`` replaced by their objects."""
    if isinstance(node, SList):
        return "(" + " ".join(unparse(x, binding) for x in node) + ")"
    return binding.get(node, node) if binding else node


@dataclass
class _Scope:
    """What a condition or effect may name: its file, the variables bound, the objects, where it is."""

    path: str
    domain: Domain
    names: set[str]
    variables: frozenset[str]
    where: str

    def bind(self, variables, path_line: int) -> _Scope:
        pairs = typed_list(list(variables), self.path, path_line)
        for _, kind in pairs:
            _check_type(kind, self.domain, self.path, path_line)
        return _Scope(self.path, self.domain, self.names, self.variables | {v for v, _ in pairs}, self.where)

    def fail(self, node, what: str):
        line = node.line if isinstance(node, SList) else 0
        raise PlanningError(f"{_where(self.path, line)}: {what} in {self.where}")


def _check_type(kind: str, domain: Domain, path: str, line: int) -> None:
    for t in (kind[len("either:"):].split(",") if kind.startswith("either:") else [kind]):
        if t != "object" and t not in domain.types:
            raise PlanningError(f"{_where(path, line)}: undefined type {t!r}")


def _check_term(term, scope: _Scope, node: SList) -> None:
    if isinstance(term, SList):
        scope.fail(node, f"numeric fluents are not supported: {unparse(node)}")
    if term.startswith("?"):
        if term not in scope.variables:
            scope.fail(node, f"undefined variable {term!r}")
    elif term not in scope.names:
        scope.fail(node, f"undefined object {term!r}")


def _check_atom(node: SList, scope: _Scope) -> None:
    pred = node[0] if node else None
    if not isinstance(pred, str):
        scope.fail(node, f"expected a predicate, found {unparse(node)}")
    arity = scope.domain.predicates.get(pred)
    if arity is None:
        scope.fail(node, f"undefined predicate {pred!r}")
    if arity != len(node) - 1:
        scope.fail(node, f"predicate {pred!r} takes {arity} argument{'s' if arity != 1 else ''}, "
                         f"got {len(node) - 1}: {unparse(node)}")
    for term in node[1:]:
        _check_term(term, scope, node)


def check_condition(node, scope: _Scope) -> None:
    """Raise PlanningError (file:line) for an undefined name or unsupported construct in a condition."""
    if not isinstance(node, SList):
        scope.fail(SList(), f"expected a condition, found {node!r}")
    if not node:
        return  # () is the empty conjunction
    head = node[0]
    if head in ("and", "or"):
        for child in node[1:]:
            check_condition(child, scope)
    elif head in ("not", "imply"):
        if len(node) != (2 if head == "not" else 3) or SList() in node[1:]:
            scope.fail(node, f"malformed {head}: {unparse(node)}")
        for child in node[1:]:
            check_condition(child, scope)
    elif head in ("exists", "forall"):
        if len(node) != 3 or not isinstance(node[1], SList):
            scope.fail(node, f"malformed {head}: {unparse(node)}")
        check_condition(node[2], scope.bind(node[1], node.line))
    elif head == "=":
        if len(node) != 3:
            scope.fail(node, f"malformed equality: {unparse(node)}")
        for term in node[1:]:
            _check_term(term, scope, node)
    elif head in NUMERIC_CONDITIONS:
        scope.fail(node, f"numeric fluents are not supported: {unparse(node)}")
    else:
        _check_atom(node, scope)


def check_effect(node, scope: _Scope) -> None:
    """Like :func:`check_condition`, for an effect (``total-cost`` increases are action costs)."""
    if not isinstance(node, SList):
        scope.fail(SList(), f"expected an effect, found {node!r}")
    if not node:
        return
    head = node[0]
    if head == "and":
        for child in node[1:]:
            check_effect(child, scope)
    elif head == "forall":
        if len(node) != 3 or not isinstance(node[1], SList):
            scope.fail(node, f"malformed forall: {unparse(node)}")
        check_effect(node[2], scope.bind(node[1], node.line))
    elif head == "when":
        if len(node) != 3:
            scope.fail(node, f"malformed when: {unparse(node)}")
        check_condition(node[1], scope)
        check_effect(node[2], scope)
    elif head == "not":
        if len(node) != 2 or not isinstance(node[1], SList):
            scope.fail(node, f"malformed not: {unparse(node)}")
        _check_atom(node[1], scope)
    elif head == "increase" and len(node) == 3 and node[1] == SList(["total-cost"]):
        return
    elif head in NUMERIC_EFFECTS:
        scope.fail(node, f"numeric fluents are not supported: {unparse(node)}")
    else:
        _check_atom(node, scope)


def _action_parts(action: SList, path: str) -> dict[str, object]:
    parts: dict[str, object] = {":parameters": SList(), ":precondition": SList(), ":effect": SList()}
    items = action[2:]
    for i in range(0, len(items), 2):
        key = items[i]
        if not isinstance(key, str) or key not in parts or i + 1 >= len(items):
            raise PlanningError(f"{_where(path, action.line)}: unexpected {unparse(key)!s} in action "
                                f"{action[1]!r}")
        parts[key] = items[i + 1]
    return parts


def action_parts(action: SList, path: str) -> tuple[list[tuple[str, str]], SList, SList]:
    """``(parameters, precondition, effect)`` of an ``(:action ...)`` form."""
    parts = _action_parts(action, path)
    params = parts[":parameters"]
    if not isinstance(params, SList):
        raise PlanningError(f"{_where(path, action.line)}: the parameters of {action[1]!r} are not a list")
    return typed_list(list(params), path, action.line), parts[":precondition"], parts[":effect"]


def check_pair(domain: Domain, problem: Problem) -> None:
    """Check a domain and a problem together: names defined, domain names agree (see the module doc)."""
    dpath, ppath = domain.file.path, problem.file.path
    if problem.domain_name != domain.name:
        line = problem.sections[":domain"].line
        raise PlanningError(f"{_where(ppath, line)}: the problem is for domain {problem.domain_name!r}, "
                            f"but {dpath} defines domain {domain.name!r}")
    for kind, line in domain.type_uses:
        _check_type(kind, domain, dpath, line)
    for kind in set(domain.constants.values()):
        _check_type(kind, domain, dpath, domain.file.tree.line)
    for kind in set(problem.objects.values()):
        _check_type(kind, domain, ppath, problem.sections[":objects"].line)
    consts = set(domain.constants)
    for name, sec in domain.actions.items():
        params, pre, eff = action_parts(sec, dpath)
        scope = _Scope(dpath, domain, consts, frozenset(), f"action {name!r}").bind(
            [x for p, t in params for x in (p, "-", t)], sec.line)
        check_condition(pre, scope)
        check_effect(eff, scope)
    for sec in domain.derived:
        head = sec[1]
        scope = _Scope(dpath, domain, consts, frozenset(), f"derived predicate {head[0]!r}")
        check_condition(sec[2], scope.bind(head[1:], sec.line))
    names = consts | set(problem.objects)
    scope = _Scope(ppath, domain, names, frozenset(), "the initial state")
    for fact in problem.init:
        if isinstance(fact, SList) and fact and fact[0] == "=":
            if len(fact) != 3 or not isinstance(fact[1], SList) or fact[1][0] not in domain.functions:
                scope.fail(fact, f"undefined function in {unparse(fact)}")
            continue
        if isinstance(fact, SList) and fact and fact[0] == "not":
            fact = fact[1]
        if not isinstance(fact, SList) or not fact:
            scope.fail(problem.sections[":init"], f"expected a fact, found {unparse(fact)}")
        _check_atom(fact, scope)
    check_condition(problem.goal, _Scope(ppath, domain, names, frozenset(), "the goal"))
