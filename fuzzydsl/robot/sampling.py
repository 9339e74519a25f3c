"""The ``robustness:`` section of a robot file: which plant parameters a Monte-Carlo study
varies, over which documented ranges, and how one robot's values are drawn and applied.

A sampled parameter names any numeric key of the robot description by its dotted path (the
same paths as ``--set``), so the list is declarative: a plant model's parameters are sampled
by listing their keys, with ``models: [NAME, ...]`` when an entry only makes sense for some
values of ``plant.model`` (empty: every model). Robot ``i`` of a study draws its values from
the stream keyed by ``(seed, i)`` (:mod:`fuzzydsl.sim.streams`), in list order, one number
per parameter, so a robot's values never depend on the batch or chunk it runs in.

Distributions (every draw lies in ``range``):

* ``uniform``: uniform on ``[lo, hi]``;
* ``loguniform``: ``exp`` of a uniform on ``[log lo, log hi]`` (``lo > 0``), for stiffnesses
  and other scale parameters whose spread is a factor;
* ``normal``: mean ``mean`` (default: the robot file's own value), standard deviation ``sd``,
  truncated to ``[lo, hi]`` by redrawing.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

DISTRIBUTIONS: tuple[str, ...] = ("uniform", "loguniform", "normal")
#: A truncated normal redraws at most this often before taking the nearest bound (only a
#: range far in the tail needs that many).
NORMAL_REDRAWS = 64


@dataclass(frozen=True)
class SampledParameter:
    """One varied parameter: a name for tables, the dotted key it sets, its distribution."""

    name: str
    key: str
    range: tuple[float, float]
    distribution: str = "uniform"
    sd: float = field(default=0.0, metadata={"ge": 0.0})
    mean: float = math.nan
    models: tuple[str, ...] = ()
    description: str = ""

    def _checks(self) -> list[tuple[str, str]]:
        lo, hi = self.range
        out: list[tuple[str, str]] = []
        if not (math.isfinite(lo) and math.isfinite(hi)):
            out.append(("range", "must be finite"))
        elif lo > hi:
            out.append(("range", f"must be [low, high] with low <= high, got [{lo:g}, {hi:g}]"))
        if self.distribution not in DISTRIBUTIONS:
            out.append(("distribution", f"must be one of {', '.join(DISTRIBUTIONS)}, got "
                                        f"'{self.distribution}'"))
        elif self.distribution == "loguniform" and lo <= 0:
            out.append(("range", "of a loguniform parameter must be positive"))
        elif self.distribution == "normal" and self.sd <= 0 and lo < hi:
            out.append(("sd", "must be positive for a normal parameter"))
        if not self.name.replace("_", "").isalnum():
            out.append(("name", f"must be a plain identifier, got '{self.name}'"))
        return out

    def applies_to(self, model: str) -> bool:
        """Whether this entry is sampled for plant model ``model``."""
        return not self.models or model in self.models


@dataclass(frozen=True)
class RobustnessConfig:
    """The Monte-Carlo study of a robot: ``failure_rmse_mm`` (a robot whose path RMSE is above
    it, or that diverged, counts as a failure) and the sampled ``parameters``."""

    failure_rmse_mm: float = field(default=1.0, metadata={"gt": 0.0})
    parameters: tuple[SampledParameter, ...] = ()

    def for_model(self, model: str) -> tuple[SampledParameter, ...]:
        """The entries sampled for plant model ``model``, in file order."""
        return tuple(p for p in self.parameters if p.applies_to(model))


# ------------------------------------------------------------------ keys
def _parts(key: str) -> list[str | int]:
    return [int(p) if p.isdigit() else p for p in key.split(".")]


def resolve_key(cls: type, key: str, value: Any) -> tuple[Mapping[str, Any] | None, str | None]:
    """Walk ``key`` through schema class ``cls`` (and the built ``value``, for tuple lengths).

    Returns ``(field metadata, None)`` for a numeric (float) leaf, else ``(None, problem)``."""
    node_cls: Any = cls
    node: Any = value
    meta: Mapping[str, Any] = {}
    walked: list[str] = []
    for part in _parts(key):
        here = ".".join(walked + [str(part)])
        if isinstance(part, int):
            if not isinstance(node, tuple):
                return None, f"'{here}': '{'.'.join(walked)}' is not a list"
            if part >= len(node):
                return None, f"'{here}': index out of range ({len(node)} items)"
            node = node[part]
            node_cls = type(node)
        else:
            if not dataclasses.is_dataclass(node_cls):
                return None, f"'{here}': '{'.'.join(walked)}' is not a mapping"
            fields = {f.name: f for f in dataclasses.fields(node_cls)
                      if f.init and not f.metadata.get("internal")}
            if part not in fields:
                return None, f"no key '{here}' in the robot description"
            meta = fields[part].metadata
            hint = typing.get_type_hints(node_cls)[part]
            node = getattr(node, part)
            node_cls = hint if dataclasses.is_dataclass(hint) else type(node)
            if typing.get_origin(hint) is tuple:
                node_cls = tuple
        walked.append(str(part))
    if node_cls is not float:
        return None, f"'{key}' is not a number in the robot description"
    return meta, None


def range_problem(meta: Mapping[str, Any], lo: float, hi: float) -> str | None:
    """Whether ``[lo, hi]`` breaks the target key's own constraints (``gt``/``ge``/...)."""
    for bound in (lo, hi):
        if "gt" in meta and not bound > meta["gt"]:
            return f"must stay greater than {meta['gt']:g} (the key's own limit), got {bound:g}"
        if "ge" in meta and not bound >= meta["ge"]:
            return f"must stay at least {meta['ge']:g} (the key's own limit), got {bound:g}"
        if "lt" in meta and not bound < meta["lt"]:
            return f"must stay less than {meta['lt']:g} (the key's own limit), got {bound:g}"
        if "le" in meta and not bound <= meta["le"]:
            return f"must stay at most {meta['le']:g} (the key's own limit), got {bound:g}"
    return None


def check_keys(robot: Any) -> list[tuple[tuple[str | int, ...], str]]:
    """Problems of ``robot.robustness`` that need the rest of the description: every key must
    name a number of the robot, and every range must respect that number's own limits."""
    out: list[tuple[tuple[str | int, ...], str]] = []
    seen: set[str] = set()
    for i, p in enumerate(robot.robustness.parameters):
        where: tuple[str | int, ...] = ("robustness", "parameters", i)
        if p.name in seen:
            out.append((where + ("name",), f"repeats the name '{p.name}'"))
        seen.add(p.name)
        meta, problem = resolve_key(type(robot), p.key, robot)
        if problem is not None:
            out.append((where + ("key",), f"must name a number of the robot description: "
                                          f"{problem}"))
            continue
        assert meta is not None
        bad = range_problem(meta, *p.range)
        if bad is not None:
            out.append((where + ("range",), bad))
    return out


def current_value(robot: Any, key: str) -> float:
    """The value of dotted ``key`` in ``robot``."""
    node = robot
    for part in _parts(key):
        node = node[part] if isinstance(part, int) else getattr(node, part)
    return float(node)


def with_values(robot: Any, values: Mapping[str, float]) -> Any:
    """A copy of ``robot`` with each dotted key of ``values`` set (keys checked beforehand)."""
    for key, value in values.items():
        robot = _set(robot, _parts(key), float(value))
    return robot


def _set(node: Any, parts: Sequence[str | int], value: float) -> Any:
    head, rest = parts[0], parts[1:]
    if isinstance(head, int):
        items = list(node)
        items[head] = _set(items[head], rest, value) if rest else value
        return tuple(items)
    new = _set(getattr(node, head), rest, value) if rest else value
    return dataclasses.replace(node, **{head: new})


# --------------------------------------------------------------- drawing
def draw(params: Sequence[SampledParameter], robot: Any, rng: np.random.Generator) -> np.ndarray:
    """One robot's values ``(P,)``, one draw per parameter in order, from its own ``rng``."""
    out = np.empty(len(params))
    for j, p in enumerate(params):
        lo, hi = p.range
        u = rng.random()
        if lo == hi:
            out[j] = lo
        elif p.distribution == "uniform":
            out[j] = lo + (hi - lo) * u
        elif p.distribution == "loguniform":
            out[j] = math.exp(math.log(lo) + (math.log(hi) - math.log(lo)) * u)
        else:
            mean = current_value(robot, p.key) if math.isnan(p.mean) else p.mean
            x = math.nan
            for _ in range(NORMAL_REDRAWS):
                x = mean + p.sd * rng.standard_normal()
                if lo <= x <= hi:
                    break
            out[j] = min(max(x, lo), hi)
    return out
