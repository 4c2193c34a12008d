"""Issue #12 "Done when": no vehicle-specific branch outside the model family and the data files.

The source is parsed (``ast``) and every string literal that names a shipped vehicle, a model family or a
full plant (``SHIPPED_VEHICLES``, ``FAMILIES``, the registered full plants: read from the registries, so a
new vehicle joins the check by itself) is allowed only in the files below, each for a reason: the data and
registry modules where such facts live (DEVELOPERS.md CONTRIBUTING), and a family's own modules naming
their family.  Substring tests (``"remus" in vehicle.name``, ``name.startswith("nps")``) are refused
everywhere.  Any other file that names one has grown a vehicle-specific branch or default: move the fact to
``vehicles/registry.py`` (defaults), a vehicle TOML or the family's registry entry.
"""

from __future__ import annotations

import ast
import functools
from pathlib import Path

import pytest

import auvtrack
from auvtrack.simulation import plants
from auvtrack.vehicles.registry import FAMILIES, SHIPPED_VEHICLES

SRC = Path(auvtrack.__file__).parent

_VEHICLES_DATA = "the vehicle data/defaults registry: where a shipped vehicle and a family default are named"
_LOADER = "a family's TOML loader: its shipped files and the family it reads"
_FAMILY_REGISTRY = "a registry keyed by model family (one entry per family)"
_OWN_FAMILY = "a module of one model family naming its own family or plant"

ALLOWED: dict[str, tuple[frozenset[str], str]] = {
    "vehicles/registry.py": (frozenset(SHIPPED_VEHICLES) | frozenset(FAMILIES), _VEHICLES_DATA),
    "vehicles/_params.py": (
        frozenset({"nps-auv-ii-paper", "nps-auv-ii-mss", "nps-auv-ii-design", "remus100-design", "paper6", "npsauv"}),
        _LOADER,
    ),
    "vehicles/fossen_matrix.py": (frozenset({"remus100-mss", "fossen-matrix"}), _LOADER),
    "analysis/_design_plants.py": (frozenset({"paper6", "npsauv", "fossen-matrix", "remus100"}), _FAMILY_REGISTRY),
    "planning/_full.py": (frozenset({"npsauv", "fossen-matrix"}), _FAMILY_REGISTRY),
    "control/constrained.py": (frozenset({"npsauv", "fossen-matrix"}), _FAMILY_REGISTRY),
    "control/nmpc.py": (frozenset({"npsauv"}), _FAMILY_REGISTRY),
    "presentation/commands/model.py": (frozenset({"npsauv", "remus100"}), _FAMILY_REGISTRY),
    "presentation/commands/simulate.py": (frozenset({"remus100"}), _FAMILY_REGISTRY),
    "control/constrained_remus.py": (frozenset({"fossen-matrix"}), _OWN_FAMILY),
    "models/npsauv.py": (frozenset({"npsauv"}), _OWN_FAMILY),
    "models/npsauv_params.py": (frozenset({"npsauv"}), _OWN_FAMILY),
    "simulation/npsauv_plant.py": (frozenset({"npsauv"}), _OWN_FAMILY),
    "simulation/batch_full.py": (frozenset({"npsauv"}), _OWN_FAMILY),
    "simulation/paper_plant.py": (frozenset({"paper6"}), _OWN_FAMILY),
    "simulation/remus_plant.py": (frozenset({"fossen-matrix", "remus100"}), _OWN_FAMILY),
    "simulation/path_following_scenario.py": (frozenset({"remus100"}), _OWN_FAMILY + " (REMUS ALOS3D scenarios)"),
    "simulation/path_following_plants.py": (frozenset({"remus100", "npsauv"}), _FAMILY_REGISTRY + " (ALOS3D_LOOPS)"),
    "analysis/path_following_gains.py": (
        frozenset({"remus100-design", "nps-auv-ii-design"}),
        "the alos3d gains rule names the vehicle MSS's gains were set for and the one it scales them to "
        "(a derivation; its numbers are data in control/data/alos3d_npsauv.toml)",
    ),
}
"""File (relative to src/auvtrack) -> (the names it may spell, why)."""


def vehicle_names() -> frozenset[str]:
    """Shipped vehicles, model families and full-plant names (the design plant ``paper`` is also a mode)."""
    full_plants = {p for p in plants.registered_plants() if plants.get_plant(p).full}
    return frozenset(SHIPPED_VEHICLES) | frozenset(FAMILIES) | frozenset(full_plants)


def _substring_tests(tree: ast.AST) -> list[tuple[int, str]]:
    """``"x" in s`` / ``s.startswith("x")``-style tests with a string literal on the searching side."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Compare) and isinstance(node.left, ast.Constant) and isinstance(node.left.value, str):
            if any(isinstance(op, ast.In | ast.NotIn) for op in node.ops):
                found.append((node.lineno, node.left.value))
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
            if node.func.attr in ("startswith", "endswith", "find", "index", "count"):
                for arg in node.args:
                    elts = arg.elts if isinstance(arg, ast.Tuple) else [arg]
                    found += [
                        (e.lineno, e.value) for e in elts if isinstance(e, ast.Constant) and isinstance(e.value, str)
                    ]
    return found


def find_vehicle_literals(root: Path, names: frozenset[str]) -> dict[str, list[tuple[int, str]]]:
    """{file relative to root: [(line, literal)]} of literals naming ``names`` (exactly, or as a substring test)."""
    hits: dict[str, list[tuple[int, str]]] = {}
    for path in sorted(root.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        found = [
            (n.lineno, n.value)
            for n in ast.walk(tree)
            if isinstance(n, ast.Constant) and isinstance(n.value, str) and n.value in names
        ]
        found += [(ln, s) for ln, s in _substring_tests(tree) if len(s) >= 3 and any(s in name for name in names)]
        if found:
            hits[path.relative_to(root).as_posix()] = sorted(found)
    return hits


@functools.cache
def _src_hits() -> dict[str, list[tuple[int, str]]]:
    return find_vehicle_literals(SRC, vehicle_names())


def _violations(root: Path, names: frozenset[str]) -> list[str]:
    out = []
    hits = _src_hits() if root == SRC else find_vehicle_literals(root, names)
    for rel, found in hits.items():
        allowed = ALLOWED.get(rel, (frozenset(), ""))[0]
        out += [f"src/auvtrack/{rel}:{line}: {lit!r}" for line, lit in found if lit not in allowed]
    return out


def test_names_come_from_the_registries() -> None:
    names = vehicle_names()
    assert {"nps-auv-ii-paper", "nps-auv-ii-mss", "remus100-mss", "paper6", "npsauv", "fossen-matrix"} <= names
    assert "paper" not in names and "full" not in names


def test_no_vehicle_names_outside_the_data_and_family_modules() -> None:
    bad = _violations(SRC, vehicle_names())
    assert not bad, (
        "vehicle or family names outside the registries (move the fact to vehicles/registry.py, a vehicle "
        "TOML or the family's registry entry; or, if the file is a registry, add it to ALLOWED with a reason):\n"
        + "\n".join(bad)
    )


def test_allow_list_is_not_stale() -> None:
    """Every allowed (file, name) still occurs: an allowance whose literal is gone is removed."""
    hits = _src_hits()
    stale = {
        rel: sorted(missing)
        for rel, (allowed, _) in ALLOWED.items()
        if (missing := allowed - {lit for _, lit in hits.get(rel, [])})
    }
    assert not stale, stale


@pytest.mark.parametrize(
    "planted",
    [
        'def f(v):\n    return 1.0 if v.name == "remus100-mss" else 2.0\n',
        'def f(v):\n    return {"npsauv": 1}.get(v.family)\n',
        'def f(v):\n    return "remus" in v.name\n',
        'def f(v):\n    return v.name.startswith(("x", "nps-auv"))\n',
        'X = load_vehicle("nps-auv-ii-paper")\n',
    ],
)
def test_a_planted_branch_is_found(tmp_path: Path, planted: str) -> None:
    (tmp_path / "analysis").mkdir()
    (tmp_path / "analysis" / "new_module.py").write_text(planted, encoding="utf-8")
    assert _violations(tmp_path, vehicle_names()), planted


def test_prose_is_not_a_branch(tmp_path: Path) -> None:
    (tmp_path / "m.py").write_text(
        '"""Runs on nps-auv-ii-mss."""\nMSG = f"give a full-plant vehicle (e.g. {1})"\nMODES = ("paper", "full")\n',
        encoding="utf-8",
    )
    assert not _violations(tmp_path, vehicle_names())
