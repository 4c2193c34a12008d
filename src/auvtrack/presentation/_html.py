"""The HTML layer of the reports: one Jinja2 environment (autoescaping), value formatting and plotly embedding.

Templates are package data, ``auvtrack/presentation/templates/*.html.j2``; every value a template prints is
escaped unless it is built here as :class:`markupsafe.Markup` (the plotly divs and plotly.js).  Jinja2 and
plotly are imported only when a report is rendered.
"""

from __future__ import annotations

import datetime as _dt
import functools
import json
import math
from typing import Any, TypeGuard

__all__ = ["fmt", "is_number", "flatten", "status_class", "rate", "render", "plotly_div", "generated_at"]

PLOTLY_CONFIG = {"displaylogo": False, "responsive": True}


def is_number(value: Any) -> TypeGuard[float]:
    """A finite int or float (not a bool)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def fmt(value: Any) -> str:
    """A value as shown in the reports' tables: 4 significant digits, yes/no, '–' for None."""
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        if not math.isfinite(value):
            return str(value)
        return f"{value:.4g}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(fmt(v) for v in value) + "]"
    if isinstance(value, dict):
        return json.dumps(value, sort_keys=True)
    return str(value)


def rate(value: Any) -> str:
    """A fraction as a percentage with one decimal ('–' if not a number)."""
    return "–" if not is_number(value) else f"{100 * value:.1f} %"


def status_class(status: Any) -> str:
    """CSS class of a run status: green for ok, red otherwise."""
    return "status-ok" if str(status).lower() in ("ok", "success", "converged") else "status-bad"


def flatten(obj: Any, prefix: str = ""):
    """(dotted key, value) pairs of nested dicts."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from flatten(v, f"{prefix}.{k}" if prefix else str(k))
    else:
        yield prefix, obj


def generated_at() -> str:
    return _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")


@functools.cache
def _environment():
    import jinja2

    env = jinja2.Environment(
        loader=jinja2.PackageLoader("auvtrack.presentation", "templates"),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=False,
    )
    env.filters.update(fmt=fmt, rate=rate, status_class=status_class)
    return env


def render(template: str, **context: Any) -> str:
    """Render ``templates/<template>`` with autoescaping; plotly.js is passed in as ``plotly_js``."""
    import plotly.offline
    from markupsafe import Markup

    return _environment().get_template(template).render(plotly_js=Markup(plotly.offline.get_plotlyjs()), **context)


def plotly_div(fig: Any, div_id: str, config: dict | None = None):
    """The ``<div>`` (and its ``Plotly.newPlot`` script) of a figure, plotly.js not included, as Markup."""
    from markupsafe import Markup

    text = fig.to_html(
        full_html=False,
        include_plotlyjs=False,
        config=PLOTLY_CONFIG if config is None else config,
        div_id=div_id,
        default_width="100%",
    )
    return Markup(text)
