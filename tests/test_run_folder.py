"""A run's outputs as a unit (:mod:`vkc_up.pipeline.run_folder`): staged, committed whole, one run per folder."""

from __future__ import annotations

import json
import multiprocessing
import os

import pytest

from vkc_up.pipeline.run_folder import STAGE_PREFIX, SUMMARY, RunFolder, staged_run


def _write_run(out, files: dict[str, str]) -> str:
    """Stage ``files`` and a summary listing them (as a run writes), commit; returns the run id."""
    with staged_run(out) as folder:
        for name, text in files.items():
            (folder.stage / name).write_text(f"{folder.run_id}:{text}")
        outputs = {name: str(folder.final(name)) for name in [*files, SUMMARY]}
        (folder.stage / SUMMARY).write_text(json.dumps({"run_id": folder.run_id, "outputs": outputs}))
    return folder.run_id


def test_commit_moves_every_staged_file_and_leaves_no_staging_folder(tmp_path):
    run_id = _write_run(tmp_path, {"plan.json": "p", "any_new_output.mp4": "v"})
    assert sorted(os.listdir(tmp_path)) == ["any_new_output.mp4", "plan.json", SUMMARY]
    assert json.loads((tmp_path / SUMMARY).read_text())["run_id"] == run_id


def test_a_new_run_replaces_the_previous_runs_files_and_keeps_the_users(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    _write_run(tmp_path, {"plan.json": "p", "demo.gif": "g"})
    second = _write_run(tmp_path, {"plan.json": "p"})  # no animation this time
    assert sorted(os.listdir(tmp_path)) == ["notes.txt", "plan.json", SUMMARY]
    assert (tmp_path / "plan.json").read_text().startswith(second)
    assert (tmp_path / "notes.txt").read_text() == "mine"


def test_a_failed_run_removes_its_staging_folder_and_nothing_else(tmp_path):
    first = _write_run(tmp_path, {"plan.json": "p", "demo.gif": "g"})
    before = {n: (tmp_path / n).read_bytes() for n in os.listdir(tmp_path)}
    with pytest.raises(KeyboardInterrupt):
        with staged_run(tmp_path) as folder:
            (folder.stage / "plan.json").write_text("half")
            (folder.stage / ".demo.x1y2.gif").write_text("")  # an animation being written
            raise KeyboardInterrupt
    assert {n: (tmp_path / n).read_bytes() for n in os.listdir(tmp_path)} == before
    assert json.loads((tmp_path / SUMMARY).read_text())["run_id"] == first


def test_staging_folders_are_hidden_and_distinct(tmp_path):
    a, b = RunFolder(tmp_path), RunFolder(tmp_path)
    a.open(), b.open()
    assert a.stage != b.stage and a.stage.name.startswith(STAGE_PREFIX)
    a.discard()
    b.discard()
    assert os.listdir(tmp_path) == []


def _commit_many(out: str, tag: str, n: int) -> None:
    for i in range(n):
        _write_run(out, {f"f{k}.txt": f"{tag}{i}" for k in range(6)})


def test_concurrent_runs_leave_one_complete_run(tmp_path):
    """Two processes committing into one folder over and over: at the end, every file is of the run
    its summary names."""
    procs = [multiprocessing.get_context("fork").Process(target=_commit_many, args=(str(tmp_path), t, 40))
             for t in "ab"]
    for p in procs:
        p.start()
    for p in procs:
        p.join(60)
        assert p.exitcode == 0
    run_id = json.loads((tmp_path / SUMMARY).read_text())["run_id"]
    names = sorted(os.listdir(tmp_path))
    assert names == sorted([SUMMARY, *(f"f{k}.txt" for k in range(6))])
    assert all((tmp_path / n).read_text().startswith(run_id) for n in names if n != SUMMARY)
