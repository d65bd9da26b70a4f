"""Run outputs without the fields that differ from run to run (times, paths, run ids), for comparing
two runs of the same task and seed."""

#: summary / plan keys that hold wall or CPU times (or paths, or the run id), which differ from run to run
_VOLATILE = ("time", "cpu", "load_after", "lapkt_", "wall", "outputs", "search_s", "run_id")


def stable(doc):
    """``doc`` without its time fields (``trajectory_duration_s`` is planned motion, not a time)."""
    if isinstance(doc, dict):
        return {k: stable(v) for k, v in doc.items()
                if k == "trajectory_duration_s" or not any(t in k for t in _VOLATILE)}
    if isinstance(doc, list):
        return [stable(x) for x in doc]
    return doc
