"""Render the C header of a system from the Jinja2 templates."""

from __future__ import annotations

from functools import lru_cache

import jinja2

from fuzzydsl.backends.c.emit import prepare
from fuzzydsl.errors import FzError
from fuzzydsl.ir import nodes as ir


@lru_cache(maxsize=1)
def _env() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.PackageLoader("fuzzydsl.backends.c", "templates"),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )
    return env


def render_header(system: ir.System, real: str = "double", prefix: str | None = None,
                  tables: str = "auto", rule_tables: str = "auto") -> str:
    """The C99 header for ``system``: ``real`` is ``double`` or ``float``; ``prefix`` names
    everything it defines (default: the system name in snake case); ``tables``: which output
    terms are precomputed on their grid into ``static const`` arrays (``auto``: those that
    cost a transcendental call per point; ``always``; ``never``, the smallest flash);
    ``rule_tables``: which rule blocks become index tables and a loop (``auto``: big ones,
    see :mod:`fuzzydsl.backends.c.rule_tables`; ``always``; ``never``)."""
    if not system.outputs:
        raise FzError(f"system '{system.name}' has no outputs: nothing to compile", system.span)
    view = prepare(system, real=real, prefix=prefix, tables=tables, rule_tables=rule_tables)
    env = _env()
    text = env.get_template("header.h.j2").render(**view, F=view["fn"])
    # one blank line at most, for stable, readable output
    out: list[str] = []
    for line in text.splitlines():
        if line.strip() == "" and out and out[-1] == "":
            continue
        out.append(line.rstrip())
    return "\n".join(out).rstrip("\n") + "\n"
