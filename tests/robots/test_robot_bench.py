"""benchmarks/robots.py runs its robot × task × start grid on the planner sweep's executors: the same
rows on this machine and on a (local) Dask cluster.

Compared: the grid (robot, task, start, in order), each run's outcome and its actions. The costs are
not: the motion layer's searches are still capped by the wall clock in places (RRT-Connect's
deadline, IK restarts), so two runs of one start differ in path length on any executor, even two in
one process; they join the comparison when the searches are bounded by counts (issue 21)."""

from __future__ import annotations

import pytest

from vkc_up.commands.bench import load_bench


def _deterministic(rows):
    return [(r["robot"], r["task"], r["start"], r["success"], r["reason"], len(r["picks_s"]), len(r["places_s"]))
            for r in rows]


@pytest.mark.slow
def test_local_and_dask_give_the_same_rows():
    dask = pytest.importorskip("dask.distributed")
    bench = load_bench("robots.py")
    executors = load_bench("executors.py")
    grid = (["panda"], ["drawer"], 1, 60_000)
    local = executors.make_executor(bench.run_spec, "local", jobs=1, progress=False)
    rows = bench.run_grid(*grid, local)
    local.close()
    assert [r["start"] for r in rows] == [0] and all(r["success"] for r in rows), [r["reason"] for r in rows]
    with dask.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        remote = executors.make_executor(bench.run_spec, "dask", scheduler=cluster.scheduler_address, progress=False)
        try:
            rows_dask = bench.run_grid(*grid, remote)
        finally:
            remote.close()
    assert _deterministic(rows_dask) == _deterministic(rows)


def test_dask_without_a_scheduler_is_refused():
    executors = load_bench("executors.py")
    with pytest.raises(ValueError, match="--executor dask needs --scheduler ADDRESS"):
        executors.make_executor(len, "dask")
    with pytest.raises(ValueError, match="--jobs must be >= 1"):
        executors.make_executor(len, "local", jobs=0)
