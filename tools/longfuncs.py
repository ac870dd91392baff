"""Functions longer than a limit, counted in body lines with the docstring excluded.

    python tools/longfuncs.py src 60 [--fail]

Prints the offenders longest first and the count; with ``--fail`` exits 1 when there is any
(``make lint`` runs it: no function in src/ over 60 lines).
"""
from __future__ import annotations

import ast
import pathlib
import sys


def body_lines(node: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    """Lines from the first statement after the docstring to the end of the function (0 if none)."""
    body = node.body
    first = body[0]
    if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and isinstance(first.value.value, str):
        if len(body) == 1:
            return 0
        first = body[1]
    return int(node.end_lineno or first.lineno) - first.lineno + 1


def long_functions(root: pathlib.Path, limit: int) -> list[tuple[int, str, str, int]]:
    rows = []
    for path in sorted(root.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = body_lines(node)
                if n > limit:
                    rows.append((n, str(path), node.name, node.lineno))
    return sorted(rows, reverse=True)


def main(argv: list[str]) -> int:
    args = [a for a in argv if not a.startswith("--")]
    root = pathlib.Path(args[0] if args else "src")
    limit = int(args[1]) if len(args) > 1 else 60
    rows = long_functions(root, limit)
    for n, path, name, line in rows:
        print(f"{n:4d} lines  {path}:{line}  {name}")
    print(f"{len(rows)} function(s) over {limit} lines in {root}")
    return 1 if rows and "--fail" in argv else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
