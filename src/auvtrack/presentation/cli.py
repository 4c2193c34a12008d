"""The ``auvtrack`` command line (click).  One module per subcommand in ``.commands``.

Exit codes: 0 ok; 1 a run failed or diverged; 2 bad input (one line on stderr,
``auvtrack: error: <message>``, no traceback, no partial output file).
"""

from __future__ import annotations

import importlib
import importlib.util
import sys

import click

from ..errors import AuvtrackError

__all__ = ["main", "cli", "SUBCOMMANDS", "EXIT_OK", "EXIT_RUN_FAILED", "EXIT_BAD_INPUT"]

EXIT_OK = 0
EXIT_RUN_FAILED = 1
EXIT_BAD_INPUT = 2

# name -> module under auvtrack.presentation.commands exposing a click command `command`
SUBCOMMANDS = (
    "plan",
    "simulate",
    "reproduce",
    "analyze",
    "campaign",
    "report",
    "model",
    "vehicles",
    "design-model",
)


def _module(name: str) -> str:
    """The module of a subcommand (``design-model`` -> ``commands.design_model``)."""
    return f"{__package__}.commands.{name.replace('-', '_')}"


class _LazyGroup(click.Group):
    def list_commands(self, ctx):
        return [n for n in SUBCOMMANDS if importlib.util.find_spec(_module(n)) is not None]

    def get_command(self, ctx, name):
        if name not in SUBCOMMANDS:
            return None
        try:
            mod = importlib.import_module(_module(name))
        except ModuleNotFoundError as exc:
            if exc.name == _module(name):
                return None
            raise
        return mod.command


@click.group(cls=_LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="auvtrack")
def cli():
    """auvtrack: 3-D trajectory planning and backstepping tracking control of underactuated AUVs.

    \b
    Example:
      auvtrack reproduce --out results/    # the paper's Section IV
    """


def fail(message: str) -> None:
    """Print the one-line user error and exit with code 2."""
    click.echo(f"auvtrack: error: {message}", err=True)
    sys.exit(EXIT_BAD_INPUT)


def main(argv=None) -> None:
    """Console entry point: user mistakes become one line and exit code 2."""
    try:
        rv = cli.main(args=argv, prog_name="auvtrack", standalone_mode=False)
    except click.exceptions.Abort:
        click.echo("auvtrack: aborted", err=True)
        sys.exit(130)
    except click.exceptions.NoArgsIsHelpError as exc:
        # a group called without a subcommand: its help, as `--help` prints it, and exit 0
        click.echo(exc.ctx.get_help() if exc.ctx is not None else cli.get_help(click.Context(cli)))
        sys.exit(EXIT_OK)
    except click.UsageError as exc:
        msg = exc.format_message().replace("\n", " ")
        click.echo(f"auvtrack: error: {msg}", err=True)
        sys.exit(EXIT_BAD_INPUT)
    except click.ClickException as exc:
        click.echo(f"auvtrack: error: {exc.format_message()}", err=True)
        sys.exit(EXIT_BAD_INPUT)
    except AuvtrackError as exc:
        click.echo(f"auvtrack: error: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}", err=True)
        sys.exit(EXIT_BAD_INPUT)
    except click.exceptions.Exit as exc:
        sys.exit(exc.exit_code)
    except UnicodeDecodeError as exc:
        click.echo(f"auvtrack: error: an input file is not UTF-8 text ({exc.reason} at byte {exc.start})", err=True)
        sys.exit(EXIT_BAD_INPUT)
    except MemoryError:
        click.echo("auvtrack: error: out of memory; shorten --duration, use a longer --dt or --decimate", err=True)
        sys.exit(EXIT_BAD_INPUT)
    except OSError as exc:
        # the environment a user controls: permissions, a full or read-only disk, a directory where a file goes
        where = exc.filename if exc.filename is not None else ""
        what = exc.strerror or type(exc).__name__
        click.echo(f"auvtrack: error: {where}{': ' if where else ''}{what}", err=True)
        sys.exit(EXIT_BAD_INPUT)
    sys.exit(rv if isinstance(rv, int) else EXIT_OK)
