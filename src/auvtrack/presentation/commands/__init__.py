"""One module per ``auvtrack`` subcommand; each exposes a click command named ``command``."""

__all__: list[str] = []
