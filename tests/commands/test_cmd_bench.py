"""`vkc-up bench planners`: a tiny sweep end to end, locally and on a Dask LocalCluster."""

import json

import pytest

from vkc_up.cli import main

SMALL = ["bench", "planners", "--objects", "2,3", "--trials", "2", "--encodings", "vkc,conventional",
         "--planners", "siw,bfws,authors", "--timeout", "20", "--extend", "none", "--no-readme",
         "--no-progress"]


def _deterministic(rows):
    from vkc_up.commands.bench import load_bench

    fields = load_bench("planner_comparison.py").DETERMINISTIC_FIELDS
    return [{k: r[k] for k in fields} for r in rows]


def test_local_then_dask_give_identical_results(tmp_path, capsys):
    local = tmp_path / "local"
    assert main(SMALL + ["--jobs", "1", "--out", str(local)]) == 0
    out = capsys.readouterr().out
    assert "authors" in out and "siw" in out
    result = json.loads((local / "planners.json").read_text())
    rows = result["rows"]
    assert len(rows) == 2 * 2 * 3 * 2  # m values x encodings x planners x trials
    assert {r["status"] for r in rows} <= {"solved", "unsolvable", "timeout", "error"}
    assert all(r["status"] == "solved" for r in rows if r["planner"] != "siw")
    assert (local / "planners.csv").read_text().count("\n") == len(rows) + 1
    assert (local / "planners_time.png").stat().st_size > 1000
    assert (local / "planners_nodes.png").stat().st_size > 1000
    ratios = result["ratios"]
    assert ratios and all(r["time_ratio"] is None or r["time_ratio"] > 0 for r in ratios)

    dask = pytest.importorskip("dask.distributed")
    with dask.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                           dashboard_address=None) as cluster:
        remote = tmp_path / "dask"
        assert main(SMALL + ["--executor", "dask", "--scheduler", cluster.scheduler_address,
                             "--out", str(remote)]) == 0
    rows_dask = json.loads((remote / "planners.json").read_text())["rows"]
    assert _deterministic(rows_dask) == _deterministic(rows)


def test_bad_arguments_exit_with_a_message(capsys):
    assert main(["bench", "planners", "--timeout", "0", "--no-readme", "--extend", "none"]) == 2
    assert "--timeout must be a finite number" in capsys.readouterr().err
    assert main(["bench", "planners", "--executor", "dask", "--no-readme"]) == 2
    assert "--scheduler" in capsys.readouterr().err
    assert main(["bench", "planners", "--planners", "dfs", "--no-readme"]) == 2
    assert "unknown planner 'dfs'" in capsys.readouterr().err


def test_growth_constants_recover_known_values():
    from vkc_up.commands.bench import load_bench

    bench = load_bench("planner_comparison.py")
    rows = []
    n, d, c1, c2 = 3.0, 10, 0.75, 0.4
    for seed in range(3):
        base = {"m": 16, "phase": "main", "status": "solved", "planner": "p", "seed": seed}
        rows.append({**base, "encoding": "conventional", "nodes_generated": n ** d, "plan_length": d})
        rows.append({**base, "encoding": "vkc", "nodes_generated": (c1 * n) ** (c2 * d), "plan_length": c2 * d})
    rows.append({"m": 16, "phase": "main", "status": "timeout", "planner": "p", "seed": 9,
                 "encoding": "vkc", "nodes_generated": None, "plan_length": None})
    (g,) = bench.growth_constants(rows)
    assert g["pairs"] == 3
    assert g["c1_mean"] == pytest.approx(c1) and g["c2_median"] == pytest.approx(c2)
    assert g["N_conventional_median"] == pytest.approx(n)


def test_summary_counts_failures_and_quartiles():
    from vkc_up.commands.bench import load_bench

    bench = load_bench("planner_comparison.py")
    rows = [{"encoding": "vkc", "planner": "p", "m": 2, "status": "solved", "time_total_s": t,
             "cpu_total_s": t, "time_build_s": 0.0, "time_ground_s": 0.0, "time_search_s": t,
             "nodes_generated": 10, "nodes_expanded": 5, "plan_length": 2} for t in (1.0, 2.0, 3.0, 4.0, 5.0)]
    rows.append({**rows[0], "status": "timeout", "time_total_s": 99.0})
    (s,) = bench.summarize(rows)
    assert s["trials"] == 6 and s["solved"] == 5 and s["statuses"] == {"solved": 5, "timeout": 1}
    assert s["time_total_s"] == {"q1": 2.0, "median": 3.0, "q3": 4.0}


def test_sweeps_run_in_parts_merge_into_one_result(tmp_path, capsys):
    part = ["bench", "planners", "--objects", "2", "--trials", "2", "--encodings", "vkc", "--timeout", "20",
            "--extend", "none", "--no-readme", "--no-progress", "--jobs", "1"]
    assert main(part + ["--planners", "bfws", "--out", str(tmp_path), "--prefix", "a"]) == 0
    assert main(part + ["--planners", "siw", "--out", str(tmp_path), "--prefix", "b"]) == 0
    capsys.readouterr()
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert main(["bench", "planners", "--render", f"{a},{b}", "--out", str(tmp_path), "--prefix", "ab",
                 "--no-readme"]) == 0
    merged = json.loads((tmp_path / "ab.json").read_text())
    assert len(merged["rows"]) == 4 and len(merged["parts"]) == 2
    assert {(s["planner"], s["trials"]) for s in merged["summary"]} == {("bfws", 2), ("siw", 2)}
    assert merged["config"]["planners"] == ["bfws", "siw"]
    assert (tmp_path / "ab.csv").read_text().count("\n") == 5
    # the same runs twice would be counted twice: refused with a message
    assert main(["bench", "planners", "--render", f"{a},{a}", "--out", str(tmp_path), "--prefix", "aa",
                 "--no-readme"]) == 2
    assert "more than one of the merged results" in capsys.readouterr().err
    assert main(["bench", "planners", "--render", str(tmp_path / "missing.json"), "--no-readme"]) == 2
    assert "no such results file" in capsys.readouterr().err
