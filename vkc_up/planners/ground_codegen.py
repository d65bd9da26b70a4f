"""Generated Python for the lifted grounder's inner loops: join enumerators and ground-action builders.

Each schema's join plan (:func:`~vkc_up.planners.reachability.plan_joins`) becomes a function of nested
loops, and each schema's ground action a function from a binding to atom indices; generating them once
per schema is several times faster than interpreting the plan per binding. The sources are built from
parameter indices and ``repr()`` of names only.
"""

from __future__ import annotations

from typing import Callable

from vkc_up.planners.up_reader import LAtom, Schema

_GENERATED: dict[tuple[str, str], Callable] = {}


def generated(src: str, name: str = "") -> Callable:
    """The function that the generated Python ``src`` defines (``def name``) or is (a ``lambda``).

    The source depends only on a domain's lifted actions and the join order chosen for them, so it
    repeats from problem to problem of one domain: compiled functions are kept by their source (pure
    functions of their arguments), which saves compiling them again on every solve of that domain.
    """
    key = (src, name)
    fn = _GENERATED.get(key)
    if fn is None:
        if len(_GENERATED) >= 4096:
            _GENERATED.clear()
        if name:
            namespace: dict = {}
            exec(src, namespace)  # noqa: S102 - generated from parameter indices and repr() only
            fn = namespace[name]
        else:
            fn = eval(src)  # noqa: S307 - generated from parameter indices and repr() only
        _GENERATED[key] = fn
    return fn



def compile_enumerator(schema: Schema, steps):
    """Compile a schema's join plan into a Python function of nested loops.

    The function ``enum(facts, doms, init_static, ordered)`` returns the list of parameter tuples
    (bindings) that satisfy the positive preconditions against ``facts``, the parameters' types
    (``doms``: one set of object names per parameter; ``ordered``: the same as tuples, in the order the
    problem declares its objects, which parameters bound by no precondition are enumerated in, so
    that the order of the ground actions does not depend on string hashing) and the scheduled static
    negative / equality checks. Generating
    the loops once per schema is several times faster than interpreting the plan per binding.
    """
    n = len(schema.params)
    lines = ["def enum(facts, doms, init_static, ordered):", " lookup = facts.lookup", " sets = facts.sets",
             " out = []"]
    bound: set[int] = set()
    depth = 1

    def val(a) -> str:
        return f"v{a}" if isinstance(a, int) else repr(a)

    def emit(text: str) -> None:
        lines.append(" " * depth + text)

    def emit_checks(chks) -> None:
        for kind, item in chks:
            if kind == "neg":
                args = "".join(val(a) + ", " for a in item.args)
                emit(f"if ({args}) in init_static[{item.pred!r}]: continue")
            else:
                a, b, positive = item
                emit(f"if {val(a)} {'!=' if positive else '=='} {val(b)}: continue")

    for k, (kind, data, chks) in enumerate(steps):
        if kind == "free":
            emit(f"for v{data} in ordered[{data}]:")  # the declared order, not a set's hash order
            depth += 1
            bound.add(data)
        else:
            atom: LAtom = data
            positions, key, fresh, repeat = [], [], [], []
            seen_here: set[int] = set()
            for pos, a in enumerate(atom.args):
                if isinstance(a, int) and a not in bound:
                    if a in seen_here:
                        repeat.append((pos, a))
                    else:
                        fresh.append((pos, a))
                        seen_here.add(a)
                else:
                    positions.append(pos)
                    key.append(val(a))
            if positions:
                key_src = "(" + "".join(x + ", " for x in key) + ")"
                emit(f"for t{k} in lookup({atom.pred!r}, {tuple(positions)!r}, {key_src}):")
            else:
                emit(f"for t{k} in sets.get({atom.pred!r}, ()):")
            depth += 1
            for pos, a in fresh:
                emit(f"v{a} = t{k}[{pos}]")
                emit(f"if v{a} not in doms[{a}]: continue")
                bound.add(a)
            for pos, a in repeat:
                emit(f"if t{k}[{pos}] != v{a}: continue")
        emit_checks(chks)
    emit("out.append((" + "".join(f"v{i}, " for i in range(n)) + "))")
    lines.append(" return out")
    return generated("\n".join(lines), "enum")



def _args_src(atom: LAtom) -> str:
    parts = [f"b[{a}]" if isinstance(a, int) else repr(a) for a in atom.args]
    return "(" + "".join(p + ", " for p in parts) + ")"


def keys_fn(atoms: list[LAtom]):
    """A compiled ``binding -> ((pred, args), ...)`` for the atoms (grounding's inner loop)."""
    body = ", ".join(f"({a.pred!r}, {_args_src(a)})" for a in atoms)
    return generated(f"lambda b: ({body}{',' if atoms else ''})")



def compile_schema(schema: Schema, static: set[str]):
    """Compile one schema's ground-action builder for :func:`_build_ground_task`.

    Returns ``(build, conditional)``: ``build(b, I, G)`` maps a binding to the tuples
    ``(pre, neg, add, delete)`` of atom indices (``I`` is the atom index, ``G`` its ``get``; negative
    preconditions and deletes of atoms that are never true are dropped), and ``conditional`` lists the
    conditional effects with a key function for their target atom.
    """
    pos_dyn = [a for a in schema.pos if a.pred not in static]
    neg_dyn = [a for a in schema.neg if a.pred not in static]
    plain_add = [e.atom for e in schema.effects if e.add and not (e.pos or e.neg or e.eqs)]
    plain_del = [e.atom for e in schema.effects if not e.add and not (e.pos or e.neg or e.eqs)]
    conditional = [e for e in schema.effects if e.pos or e.neg or e.eqs]

    def key(a: LAtom) -> str:
        return f"({a.pred!r}, {_args_src(a)})"

    def dedupe(atoms: list[LAtom], src: str) -> str:
        # two atoms of one predicate may coincide when parameters are bound to the same object
        preds = [a.pred for a in atoms]
        return f"tuple(dict.fromkeys({src}))" if len(set(preds)) != len(preds) else src

    def maybe(atoms):
        if not atoms:
            return "()"
        src = "tuple(x for x in (" + "".join(f"G({key(a)}), " for a in atoms) + ") if x is not None)"
        return dedupe(atoms, src)

    # build(): each atom's key is made (and hashed) once, shared by preconditions and effects
    lines = ["def build(b, I, G):"]
    names: dict[str, str] = {}

    def var(a: LAtom) -> str:
        k = key(a)
        if k not in names:
            names[k] = f"k{len(names)}"
            lines.append(f" {names[k]} = {k}")
        return names[k]

    def must_src(atoms):
        return dedupe(atoms, "(" + "".join(f"I[{var(a)}], " for a in atoms) + ")")

    def maybe_src(atoms, tag):
        if not atoms:
            return "()"
        if len(atoms) == 1:
            lines.append(f" {tag} = G({var(atoms[0])})")
            return f"(({tag},) if {tag} is not None else ())"
        keys = "".join(f"G({var(a)}), " for a in atoms)
        return dedupe(atoms, f"tuple([x for x in ({keys}) if x is not None])")

    parts = [must_src(pos_dyn), maybe_src(neg_dyn, "n0"), must_src(plain_add), maybe_src(plain_del, "d0")]
    lines.append(f" return ({', '.join(parts)})")
    build = generated("\n".join(lines), "build")
    negs = None
    if neg_dyn or not pos_dyn:
        # for the streaming pre-pass: the negative preconditions, and whether the action is kept
        kept = "True" if plain_add else f"bool({maybe(plain_del)})"
        negs = generated(f"lambda b, G: ({maybe(neg_dyn)}, {kept})")
    return build, [(e, keys_fn([e.atom])) for e in conditional], negs
