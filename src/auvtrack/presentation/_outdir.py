"""Output directories: refuse to mix runs, clear only what auvtrack wrote, leave nothing partial.

Every command that writes a directory (``simulate``, ``reproduce``) goes through ``output_directory``:

* an existing non-empty ``--out`` is refused unless ``--force``;
* ``--force`` removes the files listed in ``--out/.auvtrack-written.json`` (the marker the previous run wrote)
  and nothing else; a non-empty directory without that marker is refused even with ``--force``;
* an output path equal to (or containing) an input is refused;
* symlinks inside ``--out`` are never followed (a symlinked subdirectory is neither cleared nor read);
* when the command fails, every file it created is removed again (and the directory, if it created it);
* on success the marker lists the files written, and ``report`` shows only those.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Union

from .._io import atomic_write_text
from ..errors import ConfigError

__all__ = [
    "MARKER",
    "output_directory",
    "check_output_directory",
    "written_files",
    "check_not_an_input",
    "check_output_file",
]

MARKER = ".auvtrack-written.json"

PathLike = Union[str, "os.PathLike[str]"]
"""A path given as text or a path object."""


def _same_or_inside(a: Path, b: Path) -> bool:
    a, b = a.resolve(), b.resolve()
    return a == b or b in a.parents or a in b.parents


def check_not_an_input(out: PathLike, inputs: Iterable[PathLike | None]) -> None:
    """Refuse an output path that is one of the inputs, holds one, or lies inside one."""
    for given in inputs:
        if given is None:
            continue
        i = Path(given)
        if i.exists() and _same_or_inside(Path(out), i):
            raise ConfigError(f"{out}: the output would overwrite the input {i}; choose another output path")


def check_output_file(out_path: PathLike, *, inputs: Iterable[PathLike | None] = (), force: bool = False) -> Path:
    """A file output: not a directory, not an input, not an existing file unless ``force``."""
    out = Path(out_path)
    if out.is_dir():
        raise ConfigError(f"{out}: is a directory; give a file name for the output")
    check_not_an_input(out, inputs)
    if out.exists() and not force:
        raise ConfigError(f"{out}: exists; choose another output file or pass --force to replace it")
    return out


def _walk_files(root: Path) -> set[str]:
    """Relative paths of every file and symlink under root; symlinked directories are not entered."""
    found: set[str] = set()
    for dirpath, dirnames, filenames in os.walk(root, followlinks=False):
        d = Path(dirpath)
        for name in filenames + [n for n in dirnames if (d / n).is_symlink()]:
            found.add((d / name).relative_to(root).as_posix())
    found.discard(MARKER)
    return found


def written_files(out: PathLike) -> list[str] | None:
    """The files the last auvtrack run wrote into ``out`` (relative paths), or None without a marker."""
    p = Path(out) / MARKER
    if not p.is_file() or p.is_symlink():
        return None
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    files = data.get("files") if isinstance(data, dict) else None
    if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
        return None
    return files


def _safe_target(out: Path, rel: str) -> Path | None:
    """``out/rel`` if it is inside ``out`` with no symlinked directory on the way, else None."""
    if Path(rel).is_absolute() or ".." in Path(rel).parts:
        return None
    p = out
    parts = Path(rel).parts
    for part in parts[:-1]:
        p = p / part
        if p.is_symlink() or not p.is_dir():
            return None
    return p / parts[-1]


def _clear(out: Path) -> None:
    files = written_files(out)
    if files is None:
        raise ConfigError(
            f"{out}: not empty and not written by auvtrack (no {MARKER}); --force only clears "
            "auvtrack's own output: choose a new --out"
        )
    dirs: set[Path] = set()
    for rel in files:
        p = _safe_target(out, rel)
        if p is None:
            continue
        if p.is_symlink() or p.is_file():
            p.unlink()
            dirs.update(q for q in p.parents if out in q.parents)
    for d in sorted(dirs, key=lambda q: len(q.parts), reverse=True):
        with contextlib.suppress(OSError):
            d.rmdir()  # only when empty: other files stay
    (out / MARKER).unlink()


def check_output_directory(out_path: PathLike, *, force: bool = False, inputs: Iterable[PathLike | None] = ()) -> bool:
    """The refusals of ``output_directory``, without touching anything (call it before a long run).

    Returns True when ``out`` holds an earlier auvtrack run that ``--force`` will clear."""
    out = Path(out_path)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"{out}: exists and is not a directory; choose a directory for --out")
    check_not_an_input(out, inputs)
    if out.is_dir() and any(out.iterdir()):
        if not force:
            raise ConfigError(
                f"{out}: not empty (an earlier run?); choose a new --out, or pass --force to "
                "replace what auvtrack wrote there"
            )
        if written_files(out) is None:
            raise ConfigError(
                f"{out}: not empty and not written by auvtrack (no {MARKER}); --force only clears "
                "auvtrack's own output: choose a new --out"
            )
        return True
    return False


@contextlib.contextmanager
def output_directory(
    out_path: PathLike, *, force: bool = False, inputs: Iterable[PathLike | None] = (), command: str = ""
) -> Iterator[Path]:
    """Context manager around everything a command writes into the directory ``out`` (see module doc)."""
    out = Path(out_path)
    created = not out.exists()
    if check_output_directory(out, force=force, inputs=inputs):
        _clear(out)
    out.mkdir(parents=True, exist_ok=True)
    before = _walk_files(out)
    try:
        yield out
        files = sorted(_walk_files(out) - before)
        atomic_write_text(out / MARKER, json.dumps({"command": command, "files": files}, indent=1) + "\n")
    except BaseException:
        if created:
            shutil.rmtree(out, ignore_errors=True)
        else:
            for rel in _walk_files(out) - before:
                p = _safe_target(out, rel)
                if p is not None:
                    with contextlib.suppress(OSError):
                        p.unlink()
            for dirpath, _dirs, _files in os.walk(out, topdown=False, followlinks=False):
                if Path(dirpath) != out:
                    with contextlib.suppress(OSError):
                        Path(dirpath).rmdir()
        raise
