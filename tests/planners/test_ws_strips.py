"""compile_strips: negations and conditional effects compiled away, checked against direct semantics."""

import itertools

import numpy as np

from vkc_up.planners.strips import TRUE_ATOM, CondEffect, GroundAction, GroundTask, compile_strips


def _apply_ground(action: GroundAction, state: frozenset) -> frozenset | None:
    if not all(a in state for a in action.pre) or any(a in state for a in action.neg):
        return None
    add, delete = set(action.add), set(action.delete)
    for ce in action.cond:
        if all(a in state for a in ce.pos) and not any(a in state for a in ce.neg):
            add |= set(ce.add)
            delete |= set(ce.delete)
    return frozenset((state - delete) | add)


def _apply_strips(action, state: frozenset) -> frozenset | None:
    _, pre, add, delete = action
    if not all(a in state for a in pre):
        return None
    return frozenset((state - set(delete)) | set(add))


def _random_task(rng, n_atoms=5, n_actions=6) -> GroundTask:
    def pick(k):
        return tuple(sorted(rng.choice(n_atoms, size=k, replace=False).tolist()))

    actions = []
    for i in range(n_actions):
        pre = pick(1)
        neg = tuple(a for a in pick(1) if a not in pre)
        cond = tuple(CondEffect(pick(1), pick(1) if rng.random() < 0.5 else (), pick(1), ())
                     for _ in range(int(rng.integers(0, 3))))
        actions.append(GroundAction(0, (str(i),), "act", pre, neg, pick(1), pick(1), cond))
    init = set(rng.choice(n_atoms, size=2, replace=False).tolist())
    return GroundTask([f"(p{i})" for i in range(n_atoms)], init, pick(1), pick(1), actions)


def test_compiled_strips_has_the_same_transitions():
    rng = np.random.default_rng(0)
    for _ in range(30):
        task = _random_task(rng)
        strips = compile_strips(task)
        n = len(task.atoms)
        comp = {a: strips.atoms.index(f"(not {task.atoms[a]})") for a in range(n)
                if f"(not {task.atoms[a]})" in strips.atoms}
        for bits in itertools.product([0, 1], repeat=n):
            state = frozenset(i for i, b in enumerate(bits) if b)
            full = state | {c for a, c in comp.items() if a not in state}
            if TRUE_ATOM in strips.atoms:
                full = full | {strips.atoms.index(TRUE_ATOM)}
            for gi, action in enumerate(task.actions):
                expected = _apply_ground(action, state)
                variants = [s for s, o in zip(strips.actions, strips.action_origin) if o == gi]
                results = {r for r in (_apply_strips(v, full) for v in variants) if r is not None}
                if expected is None:
                    assert not results
                else:
                    # exactly one variant applies, and it keeps the complement atoms consistent
                    assert len(results) == 1
                    (res,) = results
                    assert frozenset(a for a in res if a < n) == expected
                    assert all((c in res) == (a not in res) for a, c in comp.items())


def test_init_and_goal_use_complements():
    task = GroundTask(["(p)", "(q)"], {0}, (0,), (1,), [GroundAction(0, (), "noop", (0,), (), (), (1,))])
    strips = compile_strips(task)
    not_q = strips.atoms.index("(not (q))")
    assert not_q in strips.init and not_q in strips.goal
    assert strips.goal_holds_initially()
    assert [a[0] for a in strips.actions] == ["a0"]


def test_empty_preconditions_get_the_true_atom():
    task = GroundTask(["(p)"], set(), (0,), (), [GroundAction(0, (), "make", (), (), (0,), ())])
    strips = compile_strips(task)
    true_atom = strips.atoms.index(TRUE_ATOM)
    assert strips.init == [true_atom]
    assert strips.actions[0][1] == (true_atom,)


def _generated_problems():
    from pathlib import Path

    from unified_planning.io import PDDLReader

    from vkc_up.domains import build_problem
    from vkc_up.scene.generators import get_task

    data = Path(__file__).parent / "data"
    for name, kwargs in [("rearrange", {"objects": 5, "seed": 3}), ("drawer", {}), ("door", {}), ("arena", {})]:
        for encoding in ("vkc", "conventional"):
            yield f"{name}-{encoding}", build_problem(get_task(name, **kwargs), encoding)
    for domain, problem in [("vkc_domain", "vkc_p4"), ("conv_domain", "conv_p3"),
                            ("features_domain", "features_p1")]:
        yield problem, PDDLReader().parse_problem(str(data / f"{domain}.pddl"), str(data / f"{problem}.pddl"))


def test_streamed_compilation_equals_compile_strips():
    from vkc_up.planners.grounding import ground
    from vkc_up.planners.strips import StripsStream, encode_actions

    streamed = 0
    for label, problem in _generated_problems():
        messages = []
        sink = StripsStream(messages.append, chunk_size=5)
        lifted, task = ground(problem, sink=sink)
        reference = compile_strips(task)
        if not sink.started:  # a schema with conditional effects: compiled in one go afterwards
            assert any(e.pos or e.neg or e.eqs for sc in lifted.schemas for e in sc.effects), label
            continue
        streamed += 1
        st = sink.finish()
        assert (st.atoms, st.actions, st.action_origin, st.init, st.goal) == \
            (reference.atoms, reference.actions, reference.action_origin, reference.init, reference.goal), label
        # the worker gets every atom first, then every action, in chunks, in the wire format
        assert messages[0] == {"cmd": "atoms", "atoms": reference.atoms}
        flat = [x for m in messages[1:] for x in m["flat"]]
        assert all(m["cmd"] == "actions" for m in messages[1:])
        assert flat == list(encode_actions(reference.actions)), label
    assert streamed >= 8


def test_streamed_compilation_with_the_true_atom():
    # an action without preconditions and an empty initial state: the always-true atom is announced
    from vkc_up.planners.strips import StripsStream

    stream = StripsStream(None)
    stream.begin(["(p)", "(q)"], set(), (1,), (), {0}, True)
    stream.add(0, GroundAction(0, (), "flip", (), (), (0,), ()))
    stream.add(1, GroundAction(1, (), "go", (), (0,), (1,), ()))
    st = stream.finish()
    assert st.atoms == ["(p)", "(q)", "(not (p))", TRUE_ATOM]
    assert st.actions == [("a0", (3,), (0,), (2,)), ("a1", (2,), (1,), ())]
    assert st.init == [2, 3]


def test_lapkt_padding_moves_the_atom_count_off_the_slow_sizes():
    from vkc_up.planners.strips import PAD_MIN_ACTIONS, lapkt_padding

    assert lapkt_padding(4419, PAD_MIN_ACTIONS - 1) == 0  # small tasks are never padded
    for n in range(1, 20000, 7):
        pad = lapkt_padding(n, 8320)
        assert 0 <= pad <= 128
        words = -(-(n + pad) // 32)
        chunk = (4 * words + 8 + 15) // 16 * 16  # glibc's chunk for LAPKT's bit array
        assert chunk % 64 != 0, n
        if chunk_of(n) % 64 != 0:
            assert pad == 0, n


def chunk_of(n):
    return (4 * -(-n // 32) + 8 + 15) // 16 * 16
