"""Guard rail: no source file over 500 lines and no function over 80 lines in src/ (issue #11).

    python .ci/check_sizes.py                      # list every offender in src/auvtrack; exit 1 if any
    python .ci/check_sizes.py --packages models,control,analysis,simulation/_kernels
                                                   # only these paths under src/auvtrack (files or folders)

Prints each offender (``path: N lines`` / ``path:line: function NAME has N lines``) and exits 1 if
there is any in the checked paths, 0 otherwise.  ``.ci/run`` runs it with ``--packages`` listing the
packages that are clean so far; add a package to that list once it is split.
"""

from __future__ import annotations

import argparse
import ast
import sys
from pathlib import Path

MAX_FILE_LINES = 500
MAX_FUNCTION_LINES = 80
ROOT = Path(__file__).resolve().parents[1] / "src" / "auvtrack"


def offenders(path: Path, root: Path) -> list[str]:
    """The size violations of one source file, as printable lines."""
    text = path.read_text(encoding="utf-8")
    n = text.count("\n")
    rel = path.relative_to(root.parent)
    bad = []
    if n > MAX_FILE_LINES:
        bad.append(f"{rel}: {n} lines > {MAX_FILE_LINES}")
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            length = (node.end_lineno or node.lineno) - node.lineno + 1
            if length > MAX_FUNCTION_LINES:
                bad.append(f"{rel}:{node.lineno}: function {node.name} has {length} lines > {MAX_FUNCTION_LINES}")
    return bad


def source_files(packages: list[str] | None, root: Path = ROOT) -> list[Path]:
    """The .py files under ``root`` (all, or those under the given package paths, relative to ``root``)."""
    if not packages:
        return sorted(root.rglob("*.py"))
    files: set[Path] = set()
    for name in packages:
        target = root / name
        if target.is_dir():
            files.update(target.rglob("*.py"))
        elif target.with_suffix(".py").is_file():
            files.add(target.with_suffix(".py"))
        elif target.is_file():
            files.add(target)
        else:
            raise SystemExit(f"check_sizes: no package or module {name!r} under {root}")
    return sorted(files)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--packages",
        help="comma-separated paths under src/auvtrack to check (packages, subpackages or modules, "
        "e.g. models,control,vehicles/_params); default: all of src/auvtrack",
    )
    args = ap.parse_args(argv)
    packages = [p.strip() for p in args.packages.split(",") if p.strip()] if args.packages else None
    bad = [line for path in source_files(packages) for line in offenders(path, ROOT)]
    for line in bad:
        print(line)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
