"""The documentation site builds with ``mkdocs build --strict`` (no warnings)."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


pytestmark = pytest.mark.skipif(
    importlib.util.find_spec("mkdocs") is None, reason="mkdocs is not installed (pip install -e '.[docs]')"
)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """One ``mkdocs build --strict`` of the site, shared by the tests below (each used to build the same site)."""
    site = tmp_path_factory.mktemp("docs") / "site"
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "mkdocs",
            "build",
            "--strict",
            "--config-file",
            str(REPO / "mkdocs.yml"),
            "--site-dir",
            str(site),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
        cwd=REPO,
    )
    return result, site


def test_mkdocs_build_strict(built):
    result, site = built
    assert result.returncode == 0, result.stderr[-3000:]
    assert "WARNING" not in result.stderr
    api = (site / "api" / "index.html").read_text(encoding="utf-8")
    # mkdocstrings rendered the docstrings, not just the page
    for name in ("ConfigError", "load_vehicle", "J2_inverse", "paper_rhs", "write_report"):
        assert name in api
    assert (site / "report" / "index.html").is_file()


_ROLE = __import__("re").compile(r":(func|class|mod|data|meth|attr|exc|obj):`")
_REMOTE = __import__("re").compile(r"<(script|link|img)\b[^>]*\b(src|href)=\"(https?:)?//", __import__("re").I)


def test_site_is_offline_renders_math_and_has_no_raw_roles(built):
    result, site = built
    assert result.returncode == 0, result.stderr[-3000:]
    pages = list(site.rglob("*.html"))
    assert len(pages) > 10
    for page in pages:
        html = page.read_text(encoding="utf-8")
        assert not _REMOTE.search(html), f"{page.relative_to(site)} loads a remote script, style or image"
        assert not _ROLE.search(html), f"{page.relative_to(site)} has an unrendered Sphinx role"
    ctrl = (site / "controller" / "index.html").read_text(encoding="utf-8")
    assert 'class="arithmatex"' in ctrl and "katex.min.js" in ctrl
    assert (site / "assets" / "katex" / "katex.min.js").is_file()
    api = (site / "api" / "index.html").read_text(encoding="utf-8")
    for name in (
        "simulate_batch",
        "run_campaign",
        "PidLosController",
        "BacksteppingController",
        "run_section_iv",
        "wrap_angles",
    ):
        assert name in api, name
