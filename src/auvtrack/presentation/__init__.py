"""Presentation layer: CLI, figures, HTML report.  The only layer that imports click,
matplotlib and plotly (lazily) and writes user-facing files."""

__all__: list[str] = []
