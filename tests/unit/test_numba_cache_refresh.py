"""auvtrack.kernel_cache: cached kernels are dropped exactly when a kernel source changes."""

from __future__ import annotations

from pathlib import Path

from auvtrack import kernel_cache
from auvtrack.kernel_cache import drop_stale_kernels


def test_cache_dropped_only_when_a_source_changes(tmp_path: Path):
    kernels, helpers, elsewhere = (tmp_path / n for n in ("kernels", "helpers", "elsewhere"))
    for d in (kernels, helpers, elsewhere):
        (d / "__pycache__").mkdir(parents=True)
    (kernels / "kern.py").write_text("x = 1\n")
    (helpers / "helpers.py").write_text("y = 1\n")
    stamp = tmp_path / "stamp" / "kernels.sha256"
    dirs = [kernels, helpers]

    def plant() -> list[Path]:
        files = [
            kernels / "__pycache__" / "kern.f-10.py311.nbi",
            kernels / "__pycache__" / "kern.f-10.py311.1.nbc",
            helpers / "__pycache__" / "helpers.g-3.py311.nbi",
            elsewhere / "__pycache__" / "other.h-3.py311.nbi",
        ]
        for f in files:
            f.write_text("cached")
        return files

    assert drop_stale_kernels(dirs, stamp)  # first sight: records the fingerprint
    files = plant()
    assert not drop_stale_kernels(dirs, stamp)  # nothing changed: cache kept
    assert all(f.exists() for f in files)
    (helpers / "helpers.py").write_text("y = 2\n")
    assert drop_stale_kernels(dirs, stamp)  # a helper changed: every kernel cache of the sources dropped
    assert not any(f.exists() for f in files[:3])
    assert files[3].exists()  # a directory outside the kernel sources is left alone
    (tmp_path / "unrelated.py").write_text("z = 1\n")
    plant()
    assert not drop_stale_kernels(dirs, stamp)  # a file outside the sources does not invalidate
    sub = helpers / "sub"
    (sub / "__pycache__").mkdir(parents=True)
    nested = sub / "__pycache__" / "deep.k-1.py311.nbi"
    (sub / "deep.py").write_text("w = 1\n")
    nested.write_text("cached")
    assert drop_stale_kernels(dirs, stamp)  # a source in a subpackage counts, and its cache goes too
    assert not nested.exists() and not files[0].exists()


def test_package_kernel_sources_cover_every_njit_module():
    """Every src module that defines an @njit kernel lives under one of the fingerprinted directories."""
    package = Path(kernel_cache.__file__).parent
    dirs = {d.resolve() for d in kernel_cache.KERNEL_SOURCE_DIRS}
    with_kernels = [p for p in package.rglob("*.py") if "@njit" in p.read_text() and p.name != "kernel_cache.py"]
    assert with_kernels
    assert [p for p in with_kernels if not any(d in p.resolve().parents for d in dirs)] == []
