"""models._numba_cache.drop_stale_cache: cached kernels are dropped when a dependency changes."""

from __future__ import annotations

from pathlib import Path

from auvtrack.models._numba_cache import drop_stale_cache


def test_cache_dropped_only_when_a_dependency_changes(tmp_path: Path):
    kernel = tmp_path / "kern.py"
    helper = tmp_path / "helpers.py"
    kernel.write_text("x = 1\n")
    helper.write_text("y = 1\n")
    cache = tmp_path / "__pycache__"
    cache.mkdir()

    def plant() -> list[Path]:
        files = [cache / "kern.f-10.py311.nbi", cache / "kern.f-10.py311.1.nbc", cache / "other.g-3.py311.nbi"]
        for f in files:
            f.write_text("cached")
        return files

    drop_stale_cache(str(kernel), [str(helper)])          # first sight: records the fingerprint
    own_i, own_c, other = plant()
    drop_stale_cache(str(kernel), [str(helper)])          # nothing changed: cache kept
    assert own_i.exists() and own_c.exists() and other.exists()
    helper.write_text("y = 2\n")
    drop_stale_cache(str(kernel), [str(helper)])          # helper changed: this module's cache dropped
    assert not own_i.exists() and not own_c.exists()
    assert other.exists()                                  # another module's cache is left alone
