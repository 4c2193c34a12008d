"""Atomic writes: the file appears whole or not at all, with the usual permissions."""

import os
import stat

import pytest

from auvtrack._io import atomic_write, atomic_write_text


def test_atomic_write_creates_a_normal_file(tmp_path):
    p = tmp_path / "sub" / "out.txt"
    atomic_write_text(p, "hello\n")
    assert p.read_text() == "hello\n"
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(p.stat().st_mode) == 0o666 & ~mask
    assert [f.name for f in p.parent.iterdir()] == ["out.txt"]


def test_failed_write_leaves_nothing_and_keeps_the_old_file(tmp_path):
    p = tmp_path / "out.txt"
    p.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_write(p) as fh:
            fh.write("partial")
            raise RuntimeError("boom")
    assert p.read_text() == "old"
    assert [f.name for f in tmp_path.iterdir()] == ["out.txt"]
