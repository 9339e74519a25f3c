"""Entry point of the ``fuzzydsl`` command: dispatches to one module per sub-command.

Each sub-command module exposes ``register(subparsers)`` which adds its parser and sets
``func`` (taking the parsed arguments, returning an exit code).
"""

from __future__ import annotations

import argparse
import importlib
import sys
import warnings
from collections.abc import Sequence

from fuzzydsl.errors import FzError

# Sub-command modules, in the order they appear in --help.
COMMANDS: tuple[str, ...] = (
    "fuzzydsl.cli.check",
    "fuzzydsl.cli.fmt",
    "fuzzydsl.cli.eval",
    "fuzzydsl.cli.convert",
    "fuzzydsl.cli.compile",
    "fuzzydsl.cli.target",
    "fuzzydsl.cli.lint",
    "fuzzydsl.cli.test",
    "fuzzydsl.cli.watch",
    "fuzzydsl.cli.build",
    "fuzzydsl.cli.plot",
    "fuzzydsl.cli.experiment",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="fuzzydsl",
        description="Design, verify, convert and compile fuzzy logic controllers.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in COMMANDS:
        importlib.import_module(name).register(sub)
    return parser


def _show_warning(message: Warning | str, category: type[Warning], filename: str, lineno: int,
                  file: object = None, line: str | None = None) -> None:
    """Print an FzWarning as ``FILE:LINE:COL: warning: ...`` (others as Python does)."""
    from fuzzydsl.errors import FzWarning

    if isinstance(message, FzWarning):
        print(message.render(), file=sys.stderr)
    else:
        _python_show(message, category, filename, lineno, file, line)  # type: ignore[arg-type]


_python_show = warnings.showwarning


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    warnings.showwarning = _show_warning  # type: ignore[assignment]
    try:
        return int(args.func(args) or 0)
    except FzError as err:
        print(err.render(), file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        return 0
    except OSError as err:
        print(f"error: {err.filename or ''}: {err.strerror or err}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
