"""``fuzzydsl experiment NAME ...``: the paper's experiments on the simulated robot.

Each experiment is a module listed in :data:`EXPERIMENTS` that defines

* ``HELP``: one line for ``--help``;
* ``add_arguments(parser)``: its own options (the common ones below are already added);
* ``run(args) -> int``: does the work; raises :class:`fuzzydsl.errors.FzError` for user errors.

Common options of every experiment: ``--robot FILE`` (default ``robots/cr3.yaml``),
``--set KEY=VALUE`` (repeatable, dotted path into the robot YAML), ``--json OUT``,
``--plot OUT.png``, ``--seed N``. ``robot_from_args(args)`` loads the robot with the overrides.
To add an experiment (``path-following``, ``table-v``), write its module and add one line here.
"""

from __future__ import annotations

import argparse
import importlib
import json
from pathlib import Path
from typing import Any

from fuzzydsl.errors import FzError, Span

#: Sub-command name -> module implementing it, in ``--help`` order.
EXPERIMENTS: dict[str, str] = {
    "orientation-coupling": "fuzzydsl.experiments.orientation_coupling",
    "path-following": "fuzzydsl.experiments.path_following",
    "shape-selection": "fuzzydsl.experiments.shape_selection",
    "configurations": "fuzzydsl.experiments.configurations",
    "path-suite": "fuzzydsl.experiments.path_suite",
    "table-v": "fuzzydsl.experiments.table_v",
    "statics": "fuzzydsl.experiments.statics",
}

DEFAULT_ROBOT = "robots/cr3.yaml"


def add_common_arguments(parser: argparse.ArgumentParser) -> None:
    """The options every experiment accepts."""
    parser.add_argument("--robot", default=DEFAULT_ROBOT, metavar="FILE",
                        help=f"robot description YAML (default {DEFAULT_ROBOT})")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY=VALUE",
                        help="override a robot key by dotted path, e.g. plant.backlash_mm=0.2")
    parser.add_argument("--json", metavar="OUT", help="write the results as JSON")
    parser.add_argument("--plot", metavar="OUT.png", help="write the figure")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")


def robot_from_args(args: argparse.Namespace) -> Any:
    """The robot named by ``--robot`` with the ``--set`` overrides applied and validated."""
    from fuzzydsl.robot.config import load_robot

    return load_robot(args.robot, args.overrides)


def write_json(path: str | None, data: Any) -> None:
    """Write ``data`` as indented JSON to ``path`` (nothing when ``path`` is None)."""
    if not path:
        return
    try:
        Path(path).write_text(json.dumps(data, indent=2, sort_keys=False) + "\n",
                              encoding="utf-8")
    except OSError as err:
        raise FzError(f"cannot write {path}: {err.strerror}", Span(path)) from None


def register(subparsers: Any) -> None:
    """Add the ``experiment`` command and one sub-command per entry of :data:`EXPERIMENTS`."""
    parser = subparsers.add_parser(
        "experiment", help="run an experiment of the paper on the simulated robot",
        description="Run an experiment of the paper on the simulated robot.")
    sub = parser.add_subparsers(dest="experiment", metavar="EXPERIMENT")
    sub.required = True
    for name, module_name in EXPERIMENTS.items():
        try:
            module = importlib.import_module(module_name)
        except ImportError as err:  # one unfinished experiment must not break the others
            sp = sub.add_parser(name, help=f"(unavailable: {err})")
            add_common_arguments(sp)
            sp.set_defaults(func=_unavailable(name, err))
            continue
        sp = sub.add_parser(name, help=module.HELP, description=module.HELP)
        add_common_arguments(sp)
        module.add_arguments(sp)
        sp.set_defaults(func=module.run)


def _unavailable(name: str, err: ImportError) -> Any:
    def run(args: argparse.Namespace) -> int:
        raise FzError(f"experiment '{name}' is unavailable: {err}")

    return run
