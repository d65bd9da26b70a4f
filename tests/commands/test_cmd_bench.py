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
