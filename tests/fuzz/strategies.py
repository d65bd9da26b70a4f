"""Hypothesis strategies for the four input kinds of the fuzz suite, and one runner for all.

Each ``*_case`` strategy draws one input (files to write plus a ``vkc-up`` argument vector) labelled
with what it must give: ``good`` (a valid input: exit 0, ``solved`` for ``plan`` / ``solve``; or a
known unsolvable one: exit 1, ``unsolvable``), ``bad`` (exit 2) or ``unknown`` (a random mutation:
only the invariants hold). :func:`run_case` writes it into a :class:`fuzzlib.Sandbox`, runs it, checks
the invariants (:func:`fuzzlib.check_invariants`) and the label (:func:`fuzzlib.check_expectation`,
the status read from ``--json``), and counts ``hypothesis.event`` s; :func:`tally` runs a strategy's
examples and says how far they got. The test modules and ``benchmarks/fuzz.py`` share them.

* **task specs**: the generated tasks' specs as plain data (good), with one edit every loader must
  refuse (:data:`SPEC_BAD_EDITS`), or mutated by key deletion, type swaps, NaN / inf / huge / negative
  numbers, long or odd strings, unknown and non-string keys, names copied from other entries, shared
  (aliased) structures that expand exponentially, deep nesting, and a few text-level edits of the YAML;
* **PDDL**: the repository's ``pddl/`` domains and problems, as shipped or with a structured edit of
  known outcome (:mod:`pddl_edits`: still solvable, unsolvable, or bad input), so that most examples
  reach a planner; a few token-level mutations (delete, duplicate, swap, replace, deep nesting,
  truncation) as before;
* **URDF**: ``urdf/*.urdf`` as shipped, with one edit ``chain`` must refuse (:data:`URDF_BAD_EDITS`),
  or structurally mutated (elements removed or duplicated, attributes set to junk, names clashing,
  joint loops, entity declarations, truncation);
* **CLI argument vectors**: valid ``plan`` / ``solve`` / ``export`` / ``chain`` calls, as drawn or
  with one edit of known outcome (:data:`CLI_EDITS`), and a few sub-commands with flags drawn from
  their real ones and values from valid and junk pools (:func:`cli_random_case`).
"""

from __future__ import annotations

import copy
import random
import re
import xml.etree.ElementTree as ET
from collections import Counter
from dataclasses import dataclass, field
from functools import lru_cache

import yaml
from hypothesis import event, given, settings
from hypothesis import strategies as st
from hypothesis.control import currently_in_test_context

import pddl_edits
from fuzzlib import PDDL_DIR, URDF_DIR, Sandbox, check_expectation, check_invariants

#: the planner time budget of every fuzzed ``plan`` / ``solve`` call (s).
FUZZ_TIMEOUT_S = 3.0


@dataclass
class Case:
    """One fuzz input: files to write into the working folder, the arguments, and what to expect.

    Attributes:
        files: name -> text, written into the working folder.
        argv: the ``vkc-up`` arguments.
        out: the output path(s) the command may write (see :meth:`fuzzlib.Sandbox.run`).
        bad: the input is known to be bad: exit 2 (sets ``expect`` and ``label``).
        timeout_s: the ``--timeout`` given, if any.
        notes: free text, for a failing example's report.
        expect: the exit statuses the input must give (None: any of 0, 1, 2).
        statuses: the ``status`` values its ``--json`` result may have (None: any).
        label: ``good`` (valid input; ``expect`` says what it gives), ``bad`` (exit 2) or ``unknown``
            (a random mutation: only the invariants are checked).
        mutation: the name of the edit that made it (an ``hypothesis.event``).
    """

    files: dict[str, str]
    argv: list[str]
    out: str | list[str] | None = None
    bad: bool = False
    timeout_s: float | None = None
    notes: list[str] = field(default_factory=list)
    expect: tuple[int, ...] | None = None
    statuses: tuple[str, ...] | None = None
    label: str = "unknown"
    mutation: str = ""

    def __post_init__(self) -> None:
        if self.bad:
            self.expect, self.label = (2,), "bad"


def run_case(box: Sandbox, case: Case):
    """Write the case's files, run it, check the invariants and the expected status; returns the
    outcome (its ``stage`` says how far the input got). Reports ``hypothesis.event`` counts of the
    label, the edit and the stage when run inside a Hypothesis test."""
    work = box.reset()
    (work / "dir").mkdir()
    for name, text in case.files.items():
        (work / name).write_text(text, encoding="utf-8")
    outcome = box.run(case.argv, out=case.out)
    check_invariants(outcome, bad=case.bad, timeout_s=case.timeout_s)
    check_expectation(outcome, case.expect, case.statuses)
    if currently_in_test_context():
        event(f"label: {case.label}")
        event(f"stage: {outcome.stage}")
        if case.mutation:
            event(f"edit: {case.mutation}")
    return outcome


@dataclass
class Tally:
    """How far the examples of one strategy got: counts of stages and labels."""

    stages: Counter = field(default_factory=Counter)
    labels: Counter = field(default_factory=Counter)
    edits: Counter = field(default_factory=Counter)

    @property
    def examples(self) -> int:
        return sum(self.stages.values())

    def share(self, stage: str) -> float:
        return self.stages[stage] / self.examples if self.examples else 0.0

    def __str__(self) -> str:
        return (f"{self.examples} examples; stages {dict(sorted(self.stages.items()))}; "
                f"labels {dict(sorted(self.labels.items()))}; edits {dict(sorted(self.edits.items()))}")


#: the least share of PDDL and CLI examples that must reach a planner (a result with a status)
MIN_PLANNER_SHARE = 0.5


def assert_mostly_reaches_a_planner(counts: Tally, share: float = MIN_PLANNER_SHARE) -> None:
    """The examples reached a planner at least ``share`` of the time, and both labels occurred."""
    assert counts.share("planner") >= share, counts
    assert counts.labels["good"] and counts.labels["bad"], counts


def tally(box: Sandbox, strategy, max_examples: int) -> Tally:
    """Run ``max_examples`` examples of ``strategy`` through :func:`run_case` under the loaded
    Hypothesis profile (a failing example fails the caller, shrunk) and count how far they got.

    The counts are those of the ``hypothesis.event`` calls of :func:`run_case`; Hypothesis prints
    events only for a test decorated with ``@given`` itself, so the fuzz tests report the tally
    (``conftest.py`` prints it in pytest's terminal summary)."""
    counts = Tally()

    @settings(max_examples=max_examples)
    @given(case=strategy)
    def prop(case):
        outcome = run_case(box, case)
        counts.stages[outcome.stage] += 1
        counts.labels[case.label] += 1
        counts.edits[case.mutation or "none"] += 1

    prop()
    return counts


# ------------------------------------------------------------------------------------------ values
JUNK_SCALARS = st.one_of(
    st.none(), st.booleans(),
    st.integers(min_value=-(10 ** 6), max_value=10 ** 6),
    st.sampled_from([10 ** 400, -(10 ** 40), 2 ** 63, 0, -1]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([1e308, -1e308, 5e-324, -0.0, float("nan"), float("inf")]),
    st.text(max_size=12),
    st.sampled_from(["", " ", "x" * 5000, "1e-3", "é", "null", "~", "\x00", "a:b", "-", "../x", "<<"]),
)


def _nested(depth: int):
    value: list = []
    for _ in range(depth):
        value = [value]
    return value


def _alias_bomb(levels: int):
    """A structure of shared lists: YAML writes it with anchors in a few hundred bytes, but it expands
    to ``9 ** levels`` items."""
    value: list = [1] * 9
    for _ in range(levels):
        value = [value] * 9
    return value


JUNK_VALUES = st.one_of(
    JUNK_SCALARS,
    st.lists(JUNK_SCALARS, max_size=4),
    st.dictionaries(st.text(max_size=6), JUNK_SCALARS, max_size=3),
    st.integers(min_value=2, max_value=400).map(_nested),
    st.integers(min_value=1, max_value=7).map(_alias_bomb),
)
NON_STRING_KEYS = st.one_of(st.integers(-5, 5), st.booleans(), st.none(), st.floats(allow_nan=False))


# -------------------------------------------------------------------------------------- task specs
@lru_cache(maxsize=None)
def _base_specs() -> tuple[tuple[str, dict], ...]:
    from vkc_up.scene.generators import get_task

    tasks = [get_task("drawer"), get_task("door"), get_task("arena"), get_task("rearrange", objects=2),
             get_task("rearrange", objects=3, seed=4)]
    return tuple((t.name, t.to_dict()) for t in tasks)


def _paths(d, pre=(), seen=None):
    """Every key path of ``d``, entering each container once (earlier mutations may have put shared
    or very deep structures in) and at most 12 levels deep."""
    seen = set() if seen is None else seen
    if id(d) in seen or len(pre) >= 12:
        return
    seen.add(id(d))
    items = list(d.items()) if isinstance(d, dict) else list(enumerate(d)) if isinstance(d, list) else []
    for k, v in items:
        yield pre + (k,)
        yield from _paths(v, pre + (k,), seen)


def _parent(data, path):
    for k in path[:-1]:
        data = data[k]
    return data


def _strings_of(data) -> list[str]:
    out = []
    for p in _paths(data):
        v = _parent(data, p)[p[-1]]
        if isinstance(v, str):
            out.append(v)
    return out or ["x"]


@st.composite
def _mutate_spec(draw, data: dict) -> dict:
    paths = list(_paths(data))
    kind = draw(st.sampled_from(["delete", "junk", "swap", "unknown_key", "non_str_key", "copy_name",
                                 "alias", "deep", "number"]))
    path = draw(st.sampled_from(paths))
    parent = _parent(data, path)
    key = path[-1]
    if kind == "delete":
        del parent[key]
    elif kind == "junk":
        parent[key] = draw(JUNK_VALUES)
    elif kind == "swap":
        v = parent[key]
        parent[key] = {"v": v} if isinstance(v, list) else list(v.values()) if isinstance(v, dict) else \
            [v] if draw(st.booleans()) else str(v)
    elif kind in ("unknown_key", "non_str_key"):
        target = parent if isinstance(parent, dict) else data
        new_key = draw(st.text(min_size=1, max_size=8)) if kind == "unknown_key" else draw(NON_STRING_KEYS)
        target[new_key] = draw(JUNK_SCALARS)
    elif kind == "copy_name":
        parent[key] = draw(st.sampled_from(_strings_of(data)))
    elif kind == "alias":
        parent[key] = _alias_bomb(draw(st.integers(2, 8)))
    elif kind == "deep":
        parent[key] = _nested(draw(st.integers(50, 3000)))
    else:
        parent[key] = draw(st.sampled_from([float("nan"), float("inf"), -float("inf"), 10 ** 400, -1e-300,
                                            1e300, -5, 0]))
    return data


def _text_edit(text: str, draw) -> str:
    i = draw(st.integers(0, max(len(text) - 1, 0)))
    edit = draw(st.sampled_from(["cut", "insert", "truncate", "tab"]))
    if edit == "cut":
        return text[:i] + text[i + draw(st.integers(1, 20)):]
    if edit == "insert":
        return text[:i] + draw(st.sampled_from([":", "- ", "[", "{", "&a ", "*a", "!!python/object ", "? ", "%",
                                                "\t", "'", '"', "<<: *a\n"])) + text[i:]
    if edit == "truncate":
        return text[:i]
    return text.replace("  ", "\t", 1)


def _dump(data) -> str:
    return yaml.safe_dump(data, sort_keys=False, width=10 ** 6)


def _goal_first(d: dict) -> str:
    return next(iter(d["goal"]))


#: edits of a task spec that every loader must refuse (exit 2), each naming the entry
SPEC_BAD_EDITS = {
    "unknown_top_key": lambda d: d.update(fz_unknown=1),
    "no_goal": lambda d: d.pop("goal"),
    "no_objects": lambda d: d.pop("objects"),
    "goal_unknown_object": lambda d: d["goal"].update(fz_nobody=d["goal"][_goal_first(d)]),
    "duplicate_object": lambda d: d["objects"].append(copy.deepcopy(d["objects"][0])),
    "goal_unknown_state": lambda d: d["goal"].update({_goal_first(d): "fz_nowhere"}),
}


@st.composite
def spec_case(draw) -> Case:
    """A task spec run through ``export`` (building both encodings' PDDL) or ``plan --json`` (with a
    time budget): as generated (must succeed: exit 0, ``solved``), with one edit every loader must
    refuse (:data:`SPEC_BAD_EDITS`, exit 2), or mutated 1-3 times at random (any outcome)."""
    name, data = draw(st.sampled_from(_base_specs()))
    data = copy.deepcopy(data)
    kind = draw(st.sampled_from(["none", "none", "bad", "bad", "random", "random", "random"]))
    label, expect, mutation = "unknown", None, "random"
    if kind == "none":
        label, expect, mutation = "good", (0,), "none"
        if draw(st.booleans()):  # a fresh generated task: many distinct valid specs to draw from
            from vkc_up.scene.generators import get_task

            task = get_task("rearrange", objects=draw(st.integers(1, 4)), seed=draw(st.integers(0, 10 ** 4)))
            name, data = task.name, task.to_dict()
    elif kind == "bad":
        mutation = draw(st.sampled_from(sorted(SPEC_BAD_EDITS)))
        SPEC_BAD_EDITS[mutation](data)
        label, expect = "bad", (2,)
    else:
        for _ in range(draw(st.integers(1, 3))):
            data = draw(_mutate_spec(data))
    try:
        text = _dump(data)
    except (yaml.YAMLError, RecursionError):
        text = _dump({"name": name, "junk": "unrepresentable"})
    if kind == "random" and draw(st.integers(0, 9)) == 0:
        text = _text_edit(text, draw)
    encoding = draw(st.sampled_from(["vkc", "conventional"]))
    known = dict(bad=label == "bad", expect=expect, label=label, mutation=mutation)
    if draw(st.integers(0, 3)) == 0:
        argv = ["plan", "--task", "t.yaml", "--domain", encoding, "--timeout", str(FUZZ_TIMEOUT_S), "--json"]
        return Case({"t.yaml": text}, argv, timeout_s=FUZZ_TIMEOUT_S,
                    statuses=("solved",) if label == "good" else None, **known)
    argv = ["export", "--task", "t.yaml", "--domain", encoding, "--out", "o"] + \
        (["--spec"] if draw(st.booleans()) else [])
    return Case({"t.yaml": text}, argv, out="o", **known)


# ------------------------------------------------------------------------------------------------ PDDL
_PDDL_TOKEN = re.compile(r"\(|\)|[^\s()]+|\s+")
PDDL_JUNK = ["(", ")", "((((", "))))", ":requirements", ":strips", ":typing", "-", "?x", "?", "and", "or", "not",
             "either", "forall", "exists", "when", "=", ":action", ":parameters", ":precondition", ":effect",
             ":objects", ":init", ":goal", ":types", ":predicates", ":domain", "object", "9" * 400, "x" * 3000,
             "é", ";", "\"", "#t", "define", "increase", ":durative-action", ":constants"]
PDDL_SAMPLES = ["vkc/drawer", "vkc/door", "vkc/arena", "vkc/rearrange_m2_s0", "conventional/drawer",
                "conventional/rearrange_m2_s0"]


@lru_cache(maxsize=None)
def _pddl_tokens(sample: str, which: str) -> tuple[str, ...]:
    return tuple(_PDDL_TOKEN.findall((PDDL_DIR / sample / f"{which}.pddl").read_text()))


@st.composite
def _mutate_tokens(draw, tokens: list[str]) -> list[str]:
    words = [i for i, t in enumerate(tokens) if not t.isspace()]
    for _ in range(draw(st.integers(1, 4))):
        if not words:
            break
        i = draw(st.sampled_from(words))
        kind = draw(st.sampled_from(["delete", "duplicate", "swap", "replace", "junk", "nest", "truncate"]))
        if kind == "delete":
            tokens[i] = ""
        elif kind == "duplicate":
            tokens[i] = tokens[i] + " " + tokens[i]
        elif kind == "swap":
            j = draw(st.sampled_from(words))
            tokens[i], tokens[j] = tokens[j], tokens[i]
        elif kind == "replace":
            tokens[i] = tokens[draw(st.sampled_from(words))]
        elif kind == "junk":
            tokens[i] = draw(st.sampled_from(PDDL_JUNK))
        elif kind == "nest":
            n = draw(st.integers(10, 3000))
            tokens[i] = "(" * n + tokens[i] + ")" * n
        else:
            del tokens[i:]
            break
    return tokens


#: the planners of the PDDL examples: each solves every sample and proves the edits' unsolvable goal
PDDL_PLANNERS = ["bfws", "iws", "fd", "fd:lazy-gbfs-ff"]
#: PDDL edits drawn, repeated by weight (of 21): the samples unedited 4, edits that keep them solvable 8,
#: an unreachable goal 3, bad input 4 (``bad``: one of :data:`pddl_edits.BAD`), random token mutations
#: 2 (``tokens``), so that about 70 % of the examples reach a planner.
PDDL_EDITS = (["none"] * 4 + [e for e in pddl_edits.SOLVABLE if e != "none"] + ["drop_goal", "rename_object",
              "shuffle"] + ["unreachable_goal"] * 3 + ["bad"] * 4 + ["tokens"] * 2)


@st.composite
def pddl_token_case(draw) -> Case:
    """A domain and problem of ``pddl/``, one or both mutated token by token (any outcome)."""
    sample = draw(st.sampled_from(PDDL_SAMPLES))
    files = {}
    which = draw(st.sampled_from(["domain", "problem", "both"]))
    for part in ("domain", "problem"):
        tokens = list(_pddl_tokens(sample, part))
        if which in (part, "both"):
            tokens = draw(_mutate_tokens(tokens))
        files[f"{part}.pddl"] = "".join(tokens)
    planner = draw(st.sampled_from(["bfws", "iws", "bfws", "fd"]))
    argv = ["solve", "domain.pddl", "problem.pddl", "--planner", planner, "--timeout", str(FUZZ_TIMEOUT_S),
            "--json"]
    return Case(files, argv, timeout_s=FUZZ_TIMEOUT_S, mutation="tokens")


@st.composite
def pddl_case(draw) -> Case:
    """A domain and problem of ``pddl/``: as shipped, with a structured edit of known outcome
    (:mod:`pddl_edits`), or token-mutated; solved with a time budget and ``--json``."""
    name = draw(st.sampled_from(PDDL_EDITS))
    if name == "tokens":
        return draw(pddl_token_case())
    if name == "bad":
        name = draw(st.sampled_from(pddl_edits.BAD))
    sample = draw(st.sampled_from(PDDL_SAMPLES))
    domain, problem = ("".join(_pddl_tokens(sample, part)) for part in ("domain", "problem"))
    domain, problem = pddl_edits.edit(name, domain, problem, random.Random(draw(st.integers(0, 2 ** 16))))
    planner = draw(st.sampled_from(PDDL_PLANNERS))
    codes, statuses = pddl_edits.EXPECT[name]
    argv = ["solve", "domain.pddl", "problem.pddl", "--planner", planner, "--timeout", str(FUZZ_TIMEOUT_S),
            "--json"]
    return Case({"domain.pddl": domain, "problem.pddl": problem}, argv, timeout_s=FUZZ_TIMEOUT_S,
                bad=codes == (2,), expect=codes, statuses=statuses, label="bad" if codes == (2,) else "good",
                mutation=name)


# ------------------------------------------------------------------------------------------------ URDF
#: object URDF -> its attach link (``vkc-up chain --object F --attach LINK``).
URDF_OBJECTS = {"cube": "cube_cube_link", "stick": "stick_stick_link", "cabinet": "cabinet_handle_link",
                "drawer": "drawer_handle_link", "door": "door_handle_link", "table": "table_base_link"}
URDF_JUNK_VALUES = ["nan 0 0", "inf inf inf", "1e999 0 0", "a b c", "", "0 0 0", "1 2", "1 2 3 4", "-1",
                    "0", "1e308", "floating", "planar", "continuous", "bogus", "x" * 3000, "é", "-0"]


@lru_cache(maxsize=None)
def _urdf_text(stem: str) -> str:
    return (URDF_DIR / f"{stem}.urdf").read_text()


def _elements(root: ET.Element) -> list[tuple[ET.Element, ET.Element]]:
    """(parent, child) pairs of every element below the root."""
    return [(p, c) for p in root.iter() for c in p]


@st.composite
def _mutate_urdf(draw, root: ET.Element) -> ET.Element:
    for _ in range(draw(st.integers(1, 3))):
        pairs = _elements(root)
        if not pairs:
            break
        parent, child = draw(st.sampled_from(pairs))
        kind = draw(st.sampled_from(["remove", "duplicate", "attribute", "rename_clash", "loop", "tag"]))
        if kind == "remove":
            parent.remove(child)
        elif kind == "duplicate":
            parent.append(copy.deepcopy(child))
        elif kind == "attribute":
            attrs = sorted(child.attrib) or ["name"]
            child.set(draw(st.sampled_from(attrs)), draw(st.sampled_from(URDF_JUNK_VALUES)))
        elif kind == "rename_clash":
            names = [e.get("name") for e in root.iter() if e.get("name")] or ["x"]
            child.set("name", draw(st.sampled_from(names)))
        elif kind == "loop":
            links = [e.get("name") for e in root.findall("link")] or ["x"]
            joint = ET.SubElement(root, "joint", name=f"loop_{len(root)}", type="fixed")
            ET.SubElement(joint, "parent", link=draw(st.sampled_from(links)))
            ET.SubElement(joint, "child", link=draw(st.sampled_from(links)))
        else:
            child.tag = draw(st.sampled_from(["link", "joint", "visual", "collision", "inertial", "limit",
                                              "origin", "mesh", "bogus"]))
    return root


def _urdf_loop(root: ET.Element) -> None:
    links = [e.get("name") for e in root.findall("link")]
    joint = ET.SubElement(root, "joint", name="fz_loop", type="fixed")
    ET.SubElement(joint, "parent", link=links[-1])
    ET.SubElement(joint, "child", link=links[0])


def _urdf_dangling(root: ET.Element) -> None:
    joint = ET.SubElement(root, "joint", name="fz_dangling", type="fixed")
    ET.SubElement(joint, "parent", link=root.findall("link")[0].get("name"))
    ET.SubElement(joint, "child", link="fz_no_such_link")


def _urdf_no_links(root: ET.Element) -> None:
    for link in root.findall("link"):
        root.remove(link)


#: structural edits of a URDF that ``chain`` must refuse (exit 2); ``truncate`` cuts the text
URDF_BAD_EDITS = {
    "loop": _urdf_loop,
    "dangling_joint": _urdf_dangling,
    "no_links": _urdf_no_links,
    "duplicate_link": lambda root: root.append(copy.deepcopy(root.findall("link")[0])),
    "truncate": lambda root: None,
}


@st.composite
def urdf_case(draw) -> Case:
    """An object URDF (or, rarely, the robot's) exported by ``chain``: as shipped (exit 0), with one
    edit it must refuse (:data:`URDF_BAD_EDITS`, exit 2), or structurally mutated at random (any
    outcome)."""
    stem = draw(st.sampled_from(sorted(URDF_OBJECTS) + ["husky_ur5e"] * 1))
    kind = draw(st.sampled_from(["none", "bad", "random", "random"]))
    root = ET.fromstring(_urdf_text(stem))
    mutation = kind if kind != "bad" else draw(st.sampled_from(sorted(URDF_BAD_EDITS)))
    if kind == "random":
        root = draw(_mutate_urdf(root))
    elif kind == "bad":
        URDF_BAD_EDITS[mutation](root)
    text = ET.tostring(root, encoding="unicode")
    edit = draw(st.integers(0, 11)) if kind == "random" else None
    if edit == 0 or mutation == "truncate":
        text = text[: draw(st.integers(0, len(text) - 1))]
    elif edit == 1:  # an entity bomb in a DOCTYPE
        text = ('<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY a "aaaaaaaaaa">'
                '<!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;"><!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;">]>\n'
                + text.replace('name="', 'name="&c;', 1))
    if stem == "husky_ur5e":
        argv = ["chain", "--robot", "m.urdf", "--ee", "ur_arm_ee_link", "--out", "o/v.urdf"]
    else:
        argv = ["chain", "--object", "m.urdf", "--attach", URDF_OBJECTS[stem], "--out", "o/v.urdf"]
    known = {"none": dict(expect=(0,), label="good"), "bad": dict(bad=True)}.get(kind, {})
    return Case({"m.urdf": text}, argv, out="o", mutation=mutation, **known)


# ------------------------------------------------------------------------------------- CLI arguments
def _chain_outputs(argv: list[str]) -> list[str]:
    """What ``chain`` may write: the last ``--out`` and ``--map`` values (argparse keeps the last), the
    map defaulting to the URDF path with ``.json``."""
    import os

    def last(flag):
        idx = [i for i, a in enumerate(argv[:-1]) if a == flag]
        return argv[idx[-1] + 1] if idx else None

    urdf = last("--out") or "o"
    jmap = last("--map") or os.path.splitext(urdf)[0] + ".json"
    return [urdf, jmap]


VALUE_POOL = ["0", "1", "2", "-1", "-5", "nan", "inf", "-inf", "1e9", "9" * 50, "0.5", "", " ", "x", "x" * 3000,
              "--", "-", "drawer", "door", "arena", "rearrange", "vkc", "conventional", "fd", "bfws", "iws",
              "fd:astar-blind", "fd:'astar(nosuch())'", "rrt", "trajopt", "toppra", "ruckig", "missing.yaml",
              "dir", "file.txt", "/dev/null", "o", "o/v.urdf", "v.json", "a=1", "=", "é", "t.yaml"]
COMMAND_FLAGS = {
    "plan": ["--task", "--objects", "--seed", "--domain", "--planner", "--json"],
    "export": ["--task", "--objects", "--seed", "--domain", "--spec", "--json"],
    "solve": ["--planner", "--json"],
    "chain": ["--robot", "--object", "--attach", "--grasp", "--object-pose", "--object-q", "--robot-q", "--base",
              "--ee", "--name", "--prefix", "--joint-type", "--axis", "--map", "--json"],
    "demo": ["--objects", "--domain", "--motion", "--timing", "--seed", "--budget", "--no-render", "--json"],
    "bench": [],
    "frobnicate": [],
}
#: flags that take no value, and how many values the others take
ARITY = {"--json": 0, "--spec": 0, "--no-render": 0, "--grasp": 7, "--object-pose": 7, "--base": 3, "--axis": 3}


@st.composite
def cli_random_case(draw) -> Case:
    """A sub-command with flags from its real ones and values from :data:`VALUE_POOL` (any outcome).

    ``plan`` and ``solve`` always get ``--timeout``, ``export`` and ``chain`` always ``--out`` (so
    that "nothing outside --out" is checkable); ``demo`` always gets a task that cannot load (a full
    motion run per example would take minutes), and ``bench`` is fuzzed only at its argument parser.
    """
    command = draw(st.sampled_from(sorted(COMMAND_FLAGS)))
    argv = [command]
    files = {"file.txt": "not a task\n", "t.yaml": "name: t\nobjects: 3\n"}
    for flag in draw(st.lists(st.sampled_from(COMMAND_FLAGS[command] or ["--x"]), max_size=5)):
        argv.append(flag)
        argv += [draw(st.sampled_from(VALUE_POOL)) for _ in range(ARITY.get(flag, 1))]
    if draw(st.integers(0, 6)) == 0:
        argv.append(draw(st.sampled_from(VALUE_POOL + ["--help", "-h", "--nope"])))
    timeout = None
    out = None
    if command in ("plan", "solve"):
        timeout = FUZZ_TIMEOUT_S
        argv += ["--timeout", str(timeout)]
    if command == "solve":
        argv[1:1] = [draw(st.sampled_from([str(PDDL_DIR / "vkc/drawer/domain.pddl"), "file.txt", "missing"])),
                     draw(st.sampled_from([str(PDDL_DIR / "vkc/drawer/problem.pddl"), "file.txt", "dir"]))]
    if command in ("export", "chain", "demo"):
        out = "o"
        argv += ["--out", draw(st.sampled_from(["o", "o/v.urdf", "o/x"]))]
    if command == "demo":
        argv += ["--task", draw(st.sampled_from(["missing.yaml", "file.txt", "t.yaml", "kitchen"]))]
    if command == "chain":
        out = _chain_outputs(argv)
    if command == "plan" and "--objects" in argv:
        argv += ["--objects", draw(st.sampled_from(["1", "2", "3", "0", "-1", "300", "x"]))]
    return Case(files, argv, out=out, timeout_s=timeout, mutation="random")


#: valid values of the planning flags, for vectors that pass argument parsing
CLI_TASKS = ["drawer", "door", "arena", "rearrange", "t.yaml"]
CLI_PLANNERS = ["fd", "bfws", "iws", "fd:lazy-gbfs-ff", "bfws:search=k-BFWS"]
CLI_OBJECTS = {"cabinet": "cabinet_handle_link", "drawer": "drawer_handle_link", "stick": "stick_stick_link"}
#: edit -> whether the vector still passes (True) or must be refused with exit 2 (False)
CLI_EDITS = {"none": True, "reorder": True, "repeat_flag": True, "drop_required": False, "junk_number": False,
             "bad_choice": False, "unknown_flag": False, "unknown_task": False, "missing_file": False}
#: junk for the typed flags (each refused by its argument type or the task loader)
CLI_JUNK = {"--objects": ["0", "-1", "x", "nan", "1.5"], "--seed": ["-5", "x", "1.5"],
            "--timeout": ["0", "-1", "nan", "x"], "--domain": ["bogus", "VKC"],
            "--planner": ["nosuch", "fd:nosuch", "iws:max_width=x", "bfws:search=nope", ""]}


@lru_cache(maxsize=None)
def _task_spec_text() -> str:
    from vkc_up.scene.generators import get_task

    return _dump(get_task("rearrange", objects=2, seed=1).to_dict())


@st.composite
def _valid_vector(draw) -> tuple:
    """([command], flag groups, positional arguments, outputs, required flags) of a valid ``plan``, ``solve``,
    ``export`` or ``chain`` call."""
    command = draw(st.sampled_from(["plan"] * 10 + ["solve"] * 8 + ["export", "chain"]))
    groups, positional, out, required = [], [], None, []
    if command in ("plan", "export"):
        task = draw(st.sampled_from(CLI_TASKS))
        groups.append(["--task", task])
        required.append("--task")
        if task == "rearrange":
            groups.append(["--objects", str(draw(st.integers(1, 4)))])
            groups.append(["--seed", str(draw(st.integers(0, 5)))])
        groups.append(["--domain", draw(st.sampled_from(["vkc", "conventional"]))])
    if command == "solve":
        sample = draw(st.sampled_from(PDDL_SAMPLES))
        positional = [str(PDDL_DIR / sample / "domain.pddl"), str(PDDL_DIR / sample / "problem.pddl")]
    if command in ("plan", "solve"):
        groups.append(["--planner", draw(st.sampled_from(CLI_PLANNERS))])
        groups.append(["--timeout", str(FUZZ_TIMEOUT_S)])
        groups.append(["--json"])
    if command == "export":
        groups.append(["--out", "o"])
        required.append("--out")
        out = "o"
        if draw(st.booleans()):
            groups.append(["--spec"])
        if draw(st.booleans()):
            groups.append(["--json"])
    if command == "chain":
        groups.append(["--robot", draw(st.sampled_from(["husky_ur5e", "panda"]))])
        if draw(st.booleans()):
            obj = draw(st.sampled_from(sorted(CLI_OBJECTS)))
            groups += [["--object", str(URDF_DIR / f"{obj}.urdf")], ["--attach", CLI_OBJECTS[obj]]]
        groups.append(["--out", "o/v.urdf"])
        required.append("--out")
        if draw(st.booleans()):
            groups.append(["--json"])
        out = ["o/v.urdf", "o/v.json"]
    return [command], groups, positional, out, required


@st.composite
def cli_vector_case(draw) -> Case:
    """A valid ``plan`` / ``solve`` / ``export`` / ``chain`` vector, as is or with one edit of known
    outcome (:data:`CLI_EDITS`; seven in nine keep it valid): valid vectors must exit 0 (``solved``
    for the planning commands), broken ones 2."""
    (command,), groups, positional, out, required = draw(_valid_vector())
    edit = draw(st.sampled_from(["none"] * 5 + ["reorder", "repeat_flag", "bad", "bad"]))
    if edit == "bad":
        edit = draw(st.sampled_from([e for e, ok in CLI_EDITS.items() if not ok]))
    flags = {g[0] for g in groups}
    if edit == "reorder":
        groups = draw(st.permutations(groups))
    elif edit == "repeat_flag":  # argparse keeps the last value
        g = draw(st.sampled_from([g for g in groups if len(g) == 2]))
        groups.insert(0, [g[0], g[1]])
    elif edit == "drop_required":
        if command == "solve":
            positional = positional[:1]
        else:
            gone = draw(st.sampled_from(required))
            groups = [g for g in groups if g[0] != gone]
    elif edit == "junk_number" or edit == "bad_choice":
        typed = sorted(f for f in CLI_JUNK if f in flags and (f in ("--domain", "--planner")) == (edit == "bad_choice"))
        if not typed:
            typed = ["--seed"] if edit == "junk_number" else ["--domain"]
        flag = draw(st.sampled_from(typed))
        groups = [g for g in groups if g[0] != flag] + [[flag, draw(st.sampled_from(CLI_JUNK[flag]))]]
    elif edit == "unknown_flag":
        groups.append([draw(st.sampled_from(["--frobnicate", "--task-x", "-q"]))])
    elif edit == "unknown_task":
        if command in ("plan", "export"):
            groups = [g for g in groups if g[0] not in ("--task", "--objects", "--seed")]
            groups.append(["--task", draw(st.sampled_from(["kitchen", "missing.yaml", "file.txt", "dir"]))])
        elif command == "chain":
            groups = [g for g in groups if g[0] != "--robot"] + [["--robot", "no_such_robot"]]
        else:
            positional = [positional[0], "file.txt"]
    elif edit == "missing_file":
        if command == "solve":
            positional = ["missing.pddl", positional[1]]
        elif command == "chain":
            groups = [g for g in groups if g[0] not in ("--object", "--attach")]
            groups += [["--object", "missing.urdf"], ["--attach", "x"]]
        else:
            groups = [g for g in groups if g[0] not in ("--task", "--objects", "--seed")] + [["--task", "no.yaml"]]
    argv = [command, *positional, *(a for g in groups for a in g)]
    ok = CLI_EDITS[edit]
    files = {"file.txt": "not a task\n", "t.yaml": _task_spec_text()}
    timeout = FUZZ_TIMEOUT_S if command in ("plan", "solve") else None
    return Case(files, argv, out=out, timeout_s=timeout, bad=not ok, expect=(0,) if ok else (2,),
                statuses=("solved",) if ok and command in ("plan", "solve") else None,
                label="good" if ok else "bad", mutation=edit)


@st.composite
def cli_case(draw) -> Case:
    """A CLI vector: most from :func:`cli_vector_case` (valid, or broken in one known way: about 65 %
    reach a planner), one in twenty from :func:`cli_random_case` (flags and values drawn at random, any
    sub-command; Hypothesis draws more of these than their weight, as their variety is endless)."""
    return draw(st.sampled_from([cli_vector_case] * 19 + [cli_random_case]).flatmap(lambda make: make()))
