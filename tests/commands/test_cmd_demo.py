"""``vkc-up demo``: one drawer run through the CLI, and every bad input: one line, exit 2, nothing written."""

from __future__ import annotations

import json

import pytest
import yaml

from vkc_up.cli import main
from vkc_up.domains.generators import drawer, rearrange


def run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def _yaml(tmp_path, d):
    p = tmp_path / "t.yaml"
    p.write_text(yaml.safe_dump(d))
    return str(p)


def _missing_urdf(tmp_path):
    d = drawer().to_dict()
    d["objects"][0]["model"] = str(tmp_path / "gone.urdf")
    return ["--task", _yaml(tmp_path, d)], "model file"


def _unsolvable(tmp_path):
    d = rearrange(2, seed=0).to_dict()
    d["places"] = d["places"][:2]
    d["initial"] = {"ball_1": "table_1", "ball_2": "table_2"}
    d["goal"] = {"ball_1": "table_2", "ball_2": "table_1"}
    return ["--task", _yaml(tmp_path, d)], "no plan reaches the goal"


@pytest.mark.parametrize("make", [
    lambda t: (["--task", "kitchen"], "unknown task 'kitchen'"),
    lambda t: (["--task", "drawer", "--objects", "3"], "has a fixed set of objects"),
    _missing_urdf,
    _unsolvable,
    lambda t: (["--task", "drawer", "--out", "/proc/vkc_up_no/x"], "cannot be written"),
])
def test_bad_input_one_line_exit_2(tmp_path, capsys, make):
    extra, needle = make(tmp_path)
    out = tmp_path / "out"
    argv = ["demo"] + extra + ([] if "--out" in extra else ["--out", str(out)])
    code, stdout, err = run(argv, capsys)
    assert code == 2
    msg = [ln for ln in err.splitlines() if ln.startswith("vkc-up demo: error:")]
    assert len(msg) == 1 and needle in msg[0], err
    assert not out.exists()


def test_bad_choice_is_argparse_exit_2(capsys):
    with pytest.raises(SystemExit) as e:
        main(["demo", "--motion", "prm"])
    assert e.value.code == 2


def test_demo_drawer_json(tmp_path, capsys):
    """One CLI run end to end: Ruckig timing, JSON summary on stdout, one progress line per action
    and stage on stderr, the output files."""
    out = tmp_path / "d"
    code, stdout, err = run(["demo", "--task", "drawer", "--timing", "ruckig", "--no-render", "--json",
                             "--budget", "20", "--out", str(out)], capsys)
    doc = json.loads(stdout)
    assert code == 0, doc["reason"]
    assert doc["success"] and doc["timing"] == "ruckig" and doc["encoding"] == "vkc"
    assert [a["kind"] for a in doc["actions"]] == ["pick", "place-articulated"]
    assert doc["actions"][1]["closed_chain_checked"]
    assert sorted(p.name for p in out.iterdir()) == ["plan.json", "summary.json", "trajectory.csv",
                                                     "trajectory.json"]
    lines = [ln for ln in err.splitlines() if ln.startswith("[")]
    assert len(lines) == 4 and "motion planned" in lines[0] and "(place-vkc drawer0" in lines[3]
    assert " ok " in lines[3]
