"""The README's layout table names every package of vkc_up and every module at its top level, so a
reader finds each concept by its folder name there (``cli.py`` in the row of the commands)."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _layout_section() -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    start = text.index("\n## Layout\n")
    return text[start:text.index("\n## ", start + 1)]


def test_layout_table_names_every_package_and_top_level_module():
    table = _layout_section()
    pkg = ROOT / "vkc_up"
    packages = sorted(str(p.parent.relative_to(pkg)) for p in pkg.rglob("__init__.py") if p.parent != pkg)
    modules = sorted(p.name for p in pkg.glob("*.py") if p.name != "__init__.py")
    assert packages and modules
    missing = [p for p in packages if f"`vkc_up/{p}`" not in table and f"`{p}`" not in table]
    missing += [m for m in modules if f"`vkc_up/{m}`" not in table and f"`{m}`" not in table]
    assert missing == []
