"""Fail when a function in vkc_up/ or benchmarks/ is longer than 80 lines.

A function may stay longer if the line just above its ``def`` (or its first decorator) is a one-line
comment starting with ``# long:`` that says why; generated code is not checked.
"""

from __future__ import annotations

import ast
import pathlib
import sys

LIMIT = 80
ROOTS = ("vkc_up", "benchmarks")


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


def main() -> int:
    root = pathlib.Path(__file__).resolve().parent.parent
    found = []
    for top in ROOTS:
        for path in sorted((root / top).rglob("*.py")):
            found += long_functions(path.relative_to(root))
    for line in found:
        print(line)
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
