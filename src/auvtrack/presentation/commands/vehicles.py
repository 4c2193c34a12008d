"""``auvtrack vehicles``: the shipped vehicles (and any given by path) with their model family and actuator limits."""

from __future__ import annotations

import json

import click

__all__ = ["command", "vehicle_rows", "format_table"]


def vehicle_rows(extra_paths: tuple[str, ...] = ()) -> list[dict]:
    """One JSON-ready row per shipped vehicle (then per path given): name, family, limits, description."""
    from ...vehicles import actuator_limits, load_any_vehicle, shipped_vehicles

    return [actuator_limits(load_any_vehicle(n)).as_dict() for n in (*shipped_vehicles(), *extra_paths)]


def _cell(value) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def format_table(rows: list[dict]) -> str:
    """Fixed-width text table of ``vehicle_rows()``."""
    cols = (
        ("name", "vehicle"),
        ("family", "family"),
        ("fin_limit_deg", "fin limit [deg]"),
        ("fin_rate_limit_deg_s", "fin rate [deg/s]"),
        ("shaft_limit_rpm", "shaft [rpm]"),
        ("surge_input", "surge input"),
    )
    cells = [[title for _, title in cols]] + [[_cell(r[key]) for key, _ in cols] for r in rows]
    widths = [max(len(row[i]) for row in cells) for i in range(len(cols))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip() for row in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


@click.command("vehicles")
@click.argument("paths", nargs=-1, metavar="[PATH.toml]...")
@click.option("--json", "as_json", is_flag=True, help="Print the list as JSON.")
def command(paths: tuple[str, ...], as_json: bool) -> None:
    """List the shipped vehicles with their model family and actuator limits.

    Vehicle TOML files given as PATH are checked (loaded strictly) and listed after them.
    Use a name or a path with --vehicle on plan, simulate, reproduce, model and analyze.

    \b
    Example:
      auvtrack vehicles
      auvtrack vehicles my-auv.toml --json
    """
    rows = vehicle_rows(paths)
    if as_json:
        click.echo(json.dumps(rows, indent=2))
    else:
        click.echo(format_table(rows))
