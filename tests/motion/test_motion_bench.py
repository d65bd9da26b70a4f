"""Smoke test of benchmarks/motion_drawer.py (one tiny trial) and of its bad-input errors."""

from __future__ import annotations

import argparse
import json

import pytest

from vkc_up.commands.bench import load_bench
from vkc_up.errors import VkcError


def _args(tmp_path, **kw):
    mod = load_bench("motion_drawer.py")
    p = argparse.ArgumentParser()
    mod.add_arguments(p)
    argv = ["--out", str(tmp_path), "--trials", "1", "--no-plot"]
    for k, v in kw.items():
        argv += [f"--{k.replace('_', '-')}", str(v)]
    return mod, p.parse_args(argv)


@pytest.mark.slow
def test_one_vkc_reach_trial_writes_results(tmp_path):
    mod, args = _args(tmp_path, methods="vkc-reach", seed=3, budget=120_000)  # evaluations to spare
    result = mod.run_from_args(args)
    rows = json.loads((tmp_path / "motion_drawer.json").read_text())["rows"]
    assert len(rows) == 1 and rows[0]["method"] == "vkc-reach" and rows[0]["phase"] == "reach"
    assert (tmp_path / "motion_drawer.csv").read_text().count("\n") == 2
    assert rows[0]["success"], rows[0]["reason"]
    # every planned path is timed (TOPPRA by default) and verified
    assert rows[0]["timing_ok"] is True and rows[0]["trajectory_s"] > 0
    assert result["summary"]["vkc-reach"]["reach"]["timing_verified_rate"] == 1.0
    assert result["summary"]["vkc-reach"]["reach"]["trials"] == 1
    assert 0.0 <= rows[0]["start_x"] <= 1.0 and 0.0 <= rows[0]["start_y"] <= 5.0


def test_bad_arguments(tmp_path):
    mod, args = _args(tmp_path, methods="teleport")
    with pytest.raises(VkcError, match="unknown method"):
        mod.run_from_args(args)
    mod, args = _args(tmp_path, trials=0)
    with pytest.raises(VkcError, match="at least 1"):
        mod.run_from_args(args)


@pytest.mark.slow
def test_trajopt_back_end_runs_the_same_trial(tmp_path):
    mod, args = _args(tmp_path, methods="vkc-reach", seed=3, motion="trajopt")
    result = mod.run_from_args(args)
    assert result["meta"]["motion"] == "trajopt"
    rows = result["rows"]
    assert len(rows) == 1 and rows[0]["method"] == "vkc-reach" and rows[0]["phase"] == "reach"


def test_motion_trajopt_merge_replaces_only_the_rerun_methods(tmp_path):
    mod = load_bench("motion_trajopt.py")
    meta = {"task": "drawer", "trials": 2, "seed": 0, "plans": {}, "methods": ["vkc", "baseline"]}
    old_rows = [{"trial": t, "method": m, "phase": "reach", "success": True}
                for t in range(2) for m in ("vkc/rrt", "baseline/rrt")]
    path = tmp_path / "motion_trajopt_drawer.json"
    with pytest.raises(VkcError, match="needs an existing"):
        mod.merge(path, [], meta)
    path.write_text(json.dumps({"meta": meta, "rows": old_rows}))
    new = [{"trial": t, "method": "baseline/rrt", "phase": "reach", "success": False} for t in range(2)]
    rows, m = mod.merge(path, new, {**meta, "methods": ["baseline"], "presampled_bases": 3})
    assert sorted((r["method"], r["success"]) for r in rows) == [
        ("baseline/rrt", False), ("baseline/rrt", False), ("vkc/rrt", True), ("vkc/rrt", True)]
    assert len(m["runs"]) == 2 and m["runs"][-1]["presampled_bases"] == 3
    assert "baseline/rrt" in m["note"] and m["methods"] == ["baseline", "vkc"]
    with pytest.raises(VkcError, match="seed"):
        mod.merge(path, new, {**meta, "seed": 1})
    path.write_text("{not json")
    with pytest.raises(VkcError, match="cannot merge"):
        mod.merge(path, new, meta)
