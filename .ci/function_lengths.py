"""Fail when a function in vkc_up/ or benchmarks/ is longer than 80 lines, or a class in vkc_up/motion/
longer than 250.

A function may stay longer if the line just above its ``def`` (or its first decorator) is a one-line
comment starting with ``# long:`` that says why; generated code is not checked. A motion class has no
such way out: the motion layer is split into small classes (one module per action kind, a strategy per
path planner), and a class past 250 lines is the sign that a runner is growing back.
"""

from __future__ import annotations

import ast
import pathlib
import sys

LIMIT = 80
ROOTS = ("vkc_up", "benchmarks")
CLASS_LIMIT = 250
CLASS_ROOT = pathlib.Path("vkc_up", "motion")


def _length(node: ast.AST) -> tuple[int, int]:
    """The first line (its first decorator's, if any) and the number of lines of a def or class."""
    first = min([node.lineno] + [d.lineno for d in node.decorator_list])
    return first, node.end_lineno - first + 1


def long_functions(path: pathlib.Path) -> list[str]:
    text = path.read_text(encoding="utf-8")
    lines = text.splitlines()
    out = []
    for node in ast.walk(ast.parse(text, filename=str(path))):
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        first = min([node.lineno] + [d.lineno for d in node.decorator_list])
        n = node.end_lineno - node.lineno + 1
        if n <= LIMIT:
            continue
        above = lines[first - 2].strip() if first >= 2 else ""
        if above.startswith("# long:"):
            continue
        out.append(f"{path}:{node.lineno}: {node.name} is {n} lines (> {LIMIT}; justify with a '# long:' comment)")
    return out


def long_classes(path: pathlib.Path) -> list[str]:
    """The classes of ``path`` longer than :data:`CLASS_LIMIT` lines, decorators included."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ClassDef) and (n := _length(node)[1]) > CLASS_LIMIT:
            out.append(f"{path}:{node.lineno}: class {node.name} is {n} lines (> {CLASS_LIMIT}; split it)")
    return out


def main() -> int:
    root = pathlib.Path(__file__).resolve().parent.parent
    found = []
    for top in ROOTS:
        for path in sorted((root / top).rglob("*.py")):
            found += long_functions(path.relative_to(root))
    for path in sorted((root / CLASS_ROOT).rglob("*.py")):
        found += long_classes(path.relative_to(root))
    for line in found:
        print(line)
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
