"""Guard rail: no source file over 500 lines and no function over 80 lines in src/ (issue #11).

Prints each offender and exits 1 if there is any.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

MAX_FILE_LINES = 500
MAX_FUNCTION_LINES = 80


def main() -> int:
    root = Path(__file__).resolve().parents[1] / "src"
    bad = []
    for path in sorted(root.rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        n = text.count("\n")
        rel = path.relative_to(root)
        if n > MAX_FILE_LINES:
            bad.append(f"{rel}: {n} lines > {MAX_FILE_LINES}")
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = (node.end_lineno or node.lineno) - node.lineno + 1
                if length > MAX_FUNCTION_LINES:
                    bad.append(f"{rel}:{node.lineno}: function {node.name} has {length} lines > {MAX_FUNCTION_LINES}")
    for line in bad:
        print(line)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
