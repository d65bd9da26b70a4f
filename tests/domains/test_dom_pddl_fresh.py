"""The repository's pddl/ folder matches what `python -m vkc_up.domains.export_samples` writes."""

from vkc_up.domains.export_samples import PDDL_DIR, SAMPLES, main, stale_files


def test_pddl_folder_is_fresh():
    stale = stale_files()
    assert not stale, (f"stale files in {PDDL_DIR}: {stale}; regenerate with "
                       f"`python -m vkc_up.domains.export_samples`")


def test_check_mode_detects_a_stale_file(tmp_path, capsys):
    assert main(["--out", str(tmp_path)]) == 0
    assert main(["--out", str(tmp_path), "--check"]) == 0
    victim = tmp_path / "vkc" / next(iter(SAMPLES)) / "problem.pddl"
    victim.write_text(victim.read_text() + "\n; edited by hand\n")
    assert main(["--out", str(tmp_path), "--check"]) == 1
    assert "stale:" in capsys.readouterr().out
