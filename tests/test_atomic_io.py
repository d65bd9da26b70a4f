import os
import stat

import pytest

from vkc_up.atomic_io import atomic_target, write_files_atomic, write_text_atomic


def _mode(p):
    return stat.S_IMODE(os.stat(p).st_mode)


def test_written_files_get_umask_permissions_not_mkstemps_0600(tmp_path):
    mask = os.umask(0o022)
    try:
        p = write_text_atomic(tmp_path / "a.json", "{}\n")
        pair = write_files_atomic(tmp_path, {"b.csv": "x\n", "c.json": "[]"})
    finally:
        os.umask(mask)
    assert p.read_text() == "{}\n"
    assert _mode(p) == 0o644 and _mode(pair["b.csv"]) == 0o644
    assert sorted(f.name for f in tmp_path.iterdir()) == ["a.json", "b.csv", "c.json"]


def test_a_failed_write_leaves_neither_target_nor_temporary(tmp_path):
    (tmp_path / "keep.txt").write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_target(tmp_path / "keep.txt") as tmp:
            with open(tmp, "w") as fh:
                fh.write("half")
            raise RuntimeError("writer died")
    assert (tmp_path / "keep.txt").read_text() == "old"
    assert [f.name for f in tmp_path.iterdir()] == ["keep.txt"]


def test_a_failed_file_of_a_set_moves_none_of_them(tmp_path):
    files = {"a.txt": "fine", "b.txt": None}  # None cannot be written
    with pytest.raises(TypeError):
        write_files_atomic(tmp_path, files)
    assert list(tmp_path.iterdir()) == []


def test_a_folder_written_onto_a_dangling_link_names_the_link(tmp_path):
    """Issue 24 row 12: the error named a temporary folder beside the link's target."""
    from vkc_up.atomic_io import write_folder_atomic

    link = tmp_path / "out"
    link.symlink_to(tmp_path / "nowhere" / "x")
    with pytest.raises(FileNotFoundError) as err:
        write_folder_atomic(link, {"a.txt": "a"})
    assert err.value.filename == str(link)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
