"""Where a benchmark's independent runs execute: this machine's cores or a Dask cluster.

Both executors take the function that does one run (a module-level function, so process pools and
Dask workers unpickle it by name) and map it over picklable run specs, returning the rows in the
order of the specs whatever order they finish in: a sweep's results do not depend on where it ran.
A remote Dask worker needs the same checkout on its ``sys.path`` (the functions live in
``benchmarks.<script>``).
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from typing import Any


def _progress(total: int, desc: str, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="run", disable=not enabled, leave=False, file=sys.stderr)


class LocalExecutor:
    """Runs ``fn`` over specs on the local cores (a process pool; ``jobs=1`` runs in this process)."""

    def __init__(self, fn: Callable[[Any], dict], jobs: int, progress: bool = True) -> None:
        self.fn = fn
        self.jobs = jobs
        self.progress = progress
        self._pool = None
        if jobs > 1:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            self._pool = ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("fork"))

    def map(self, specs: Sequence[Any], desc: str) -> list[dict]:
        """``[fn(spec) for spec in specs]``, in spec order."""
        bar = _progress(len(specs), desc, self.progress)
        rows: list[dict | None] = [None] * len(specs)
        if self._pool is None:
            for i, spec in enumerate(specs):
                rows[i] = self.fn(spec)
                bar.update(1)
        else:
            from concurrent.futures import as_completed

            futures = {self._pool.submit(self.fn, spec): i for i, spec in enumerate(specs)}
            for fut in as_completed(futures):
                rows[futures[fut]] = fut.result()
                bar.update(1)
        bar.close()
        return rows  # type: ignore[return-value]

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()


class DaskExecutor:
    """Runs ``fn`` over specs on a Dask cluster (``dask.distributed.Client(scheduler)``, or a client)."""

    def __init__(self, fn: Callable[[Any], dict], scheduler, progress: bool = True) -> None:
        from dask.distributed import Client

        self.fn = fn
        self.client = scheduler if hasattr(scheduler, "submit") else Client(scheduler)
        self._own = not hasattr(scheduler, "submit")
        self.progress = progress

    def map(self, specs: Sequence[Any], desc: str) -> list[dict]:
        """``[fn(spec) for spec in specs]`` computed on the cluster, in spec order."""
        from dask.distributed import as_completed

        bar = _progress(len(specs), desc, self.progress)
        futures = self.client.map(self.fn, list(specs), pure=False)
        for _ in as_completed(futures):
            bar.update(1)
        bar.close()
        return self.client.gather(futures)

    def close(self) -> None:
        if self._own:
            self.client.close()


def make_executor(fn: Callable[[Any], dict], kind: str, *, jobs: int = 1, scheduler=None, progress: bool = True):
    """The executor ``--executor KIND`` names (``local`` with ``jobs``, ``dask`` with ``scheduler``).

    Raises:
        ValueError: ``dask`` without a scheduler, or ``jobs`` < 1.
    """
    if kind == "dask":
        if not scheduler:
            raise ValueError("--executor dask needs --scheduler ADDRESS")
        return DaskExecutor(fn, scheduler, progress=progress)
    if jobs < 1:
        raise ValueError(f"--jobs must be >= 1, got {jobs}")
    return LocalExecutor(fn, jobs, progress=progress)
