"""Robot description: typed frozen dataclasses loaded and validated from YAML (``robots/*.yaml``).

``load_robot(path, overrides)`` reads the file, applies ``--set KEY=VALUE`` overrides (dotted
paths, list items by index, values parsed as YAML) and validates everything; any problem is a
:class:`fuzzydsl.errors.FzError` whose span is the YAML line of the key, or ``--set KEY=VALUE``
when the value came from an override. Units are in the key names (``_mm``, ``_deg``, ``_n``, ...).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path as FsPath
from typing import Any

import yaml

from fuzzydsl.errors import FzError, Span
from fuzzydsl.robot.rod_config import RodConfig
from fuzzydsl.robot.sampling import RobustnessConfig, check_keys
from fuzzydsl.robot.schema import Path, build, dotted, load_yaml_with_spans, read_robot_yaml

N_SECTIONS = 3
#: ``plant.model`` values.
PLANT_MODELS = ("pcc", "cosserat")
#: Keys of a robot file that only one plant model reads (``*``: any list index; a key also
#: covers everything below it), with what the other model uses instead. Setting one of them
#: (``--set``, or a ``robustness:`` entry) for a robot of the other model is an error, not a
#: silent no-op.
MODEL_ONLY_KEYS: dict[str, tuple[tuple[str, str], ...]] = {
    "pcc": (("geometry.sections.*.bending_stiffness_nmm_per_rad",
             "the Cosserat rod's bending stiffness comes from 'rod.backbone'"),),
    "cosserat": (("rod", "the PCC plant has no rod: its backbone stiffness is "
                         "'geometry.sections.N.bending_stiffness_nmm_per_rad' and it has no "
                         "self-weight"),),
}


def _pos(doc: str = "") -> dict[str, Any]:
    return {"gt": 0.0, "doc": doc} if doc else {"gt": 0.0}


_NONNEG: dict[str, Any] = {"ge": 0.0}


@dataclass(frozen=True)
class SectionConfig:
    """One 2-DoF section: its arc length, hole offset α (Fig. 2) and mechanical limits."""

    name: str
    length_mm: float = field(metadata=_pos())
    hole_offset_deg: float = field(metadata={"ge": -180.0, "le": 180.0})
    max_bending_deg: float = field(metadata={"gt": 0.0, "le": 180.0})
    bending_stiffness_nmm_per_rad: float = field(metadata=_pos())


@dataclass(frozen=True)
class GeometryConfig:
    """Outer diameter, the radius of the circle of cable holes, and the three sections."""

    outer_diameter_mm: float = field(metadata=_pos())
    cable_hole_radius_mm: float = field(metadata=_pos())
    sections: tuple[SectionConfig, ...] = field(metadata={"length": N_SECTIONS})

    def _checks(self) -> list[tuple[str, str]]:
        if self.cable_hole_radius_mm >= self.outer_diameter_mm / 2:
            return [("cable_hole_radius_mm",
                     f"must be less than the outer radius {self.outer_diameter_mm / 2:g} mm")]
        return []

    @property
    def lengths_mm(self) -> tuple[float, ...]:
        """Arc lengths of the sections, base first."""
        return tuple(s.length_mm for s in self.sections)

    @property
    def total_length_mm(self) -> float:
        """Length of the whole robot."""
        return sum(self.lengths_mm)

    @property
    def hole_offsets_rad(self) -> tuple[float, ...]:
        """α of each section in radians (counter-clockwise from the ideal X cable)."""
        return tuple(math.radians(s.hole_offset_deg) for s in self.sections)


@dataclass(frozen=True)
class GainsConfig:
    """The gains k1..k8 of Eq. (8): ΔL1 = k1 Δl1 + k2 Δlz1, ..., ΔL6 = k7 Δl6 + k8 Δlz6."""

    k1: float
    k2: float
    k3: float
    k4: float
    k5: float
    k6: float
    k7: float
    k8: float


@dataclass(frozen=True)
class ControllerConfig:
    """Controller constants the paper gives (gains) or implies (singularity offsets, period)."""

    period_s: float = field(metadata=_pos())
    gains: GainsConfig
    delta5_mm: float
    delta6_mm: float


@dataclass(frozen=True)
class EffectsConfig:
    """Switches of the plant's nonlinearities; all false gives pure PCC."""

    elasticity: bool
    friction: bool
    backlash: bool
    misalignment: bool
    tip_load: bool


@dataclass(frozen=True)
class LoadEventConfig:
    """A mass hung at the tip from ``t_on_s`` (inclusive) to ``t_off_s`` (exclusive)."""

    mass_kg: float = field(metadata=_NONNEG)
    t_on_s: float = field(metadata=_NONNEG)
    t_off_s: float = field(metadata=_NONNEG)

    def _checks(self) -> list[tuple[str, str]]:
        if self.t_off_s <= self.t_on_s:
            return [("t_off_s", f"must be later than t_on_s = {self.t_on_s:g}")]
        return []


@dataclass(frozen=True)
class TipLoadConfig:
    """The disturbance mass experiments use, and the schedule of tip masses."""

    disturbance_mass_kg: float = field(metadata=_NONNEG)
    events: tuple[LoadEventConfig, ...] = ()
    #: a payload hanging at the tip all the time (on top of the events)
    payload_kg: float = field(default=0.0, metadata=_NONNEG)


@dataclass(frozen=True)
class PlantConfig:
    """Parameters of the simulated robot's nonlinearities (see ``fuzzydsl.sim.plant``)."""

    effects: EffectsConfig
    cable_stiffness_n_per_mm: float = field(metadata=_pos())
    cable_pretension_n: float = field(metadata=_NONNEG)
    backlash_mm: float = field(metadata=_NONNEG)
    friction_coefficient: float = field(metadata=_NONNEG)
    routing_wrap_deg: float = field(metadata=_NONNEG)
    hole_misalignment_deg: float = field(metadata=_NONNEG)
    gravity_m_per_s2: float = field(metadata=_NONNEG)
    gravity_direction: tuple[float, float, float]
    tip_load: TipLoadConfig
    #: ``pcc``: the fast constant-curvature plant (``sim/plant.py``); ``cosserat``: the
    #: Cosserat-rod plant (``sim/cosserat_plant.py``), which needs the robot's ``rod:`` section.
    model: str = "pcc"

    def _checks(self) -> list[tuple[str, str]]:
        out = []
        if math.hypot(*self.gravity_direction) == 0.0:
            out.append(("gravity_direction", "must not be the zero vector"))
        if self.model not in PLANT_MODELS:
            out.append(("model", f"must be one of {', '.join(PLANT_MODELS)}, got "
                                 f"'{self.model}'"))
        return out


@dataclass(frozen=True)
class SensorConfig:
    """The motion-capture sensor: Gaussian noise per axis (mm) and per angle (deg)."""

    noise: bool
    position_noise_mm: float = field(metadata=_NONNEG)
    orientation_noise_deg: float = field(metadata=_NONNEG)


@dataclass(frozen=True)
class RobotConfig:
    """A whole robot description (one YAML file)."""

    name: str
    geometry: GeometryConfig
    controller: ControllerConfig
    plant: PlantConfig
    sensor: SensorConfig
    robustness: RobustnessConfig = field(default_factory=RobustnessConfig)
    description: str = ""
    #: Backbone material, disks and masses for the Cosserat-rod plant (``rod_config.py``).
    rod: RodConfig | None = None
    source: str = field(default="<string>", compare=False, metadata={"internal": True})

    def _checks(self) -> list[tuple[str | tuple[str | int, ...], str]]:
        return [*self._rod_checks(), *self._model_checks(), *check_keys(self)]

    def _model_checks(self) -> list[tuple[str | tuple[str | int, ...], str]]:
        """Switches and sampled keys that the chosen plant model would silently ignore."""
        out: list[tuple[str | tuple[str | int, ...], str]] = []
        model = self.plant.model
        if model == "cosserat" and not self.plant.effects.elasticity:
            out.append((("plant", "effects", "elasticity"),
                        "false (rigid cables) is a PCC-plant switch: the Cosserat plant's "
                        "motors set cable displacements and the tension follows from the "
                        "cable's stiffness, so its cables are always elastic; set it true, or "
                        "use --set plant.model=pcc (stiffer cables: "
                        "plant.cable_stiffness_n_per_mm)"))
        for i, p in enumerate(self.robustness.parameters):
            why = model_only_key(p.key, model) if p.applies_to(model) else None
            if why is not None:
                out.append((("robustness", "parameters", i, "key"),
                            f"samples '{p.key}', which the {model} plant does not read "
                            f"({why}); add 'models: [{_other_model(model)}]' to the entry"))
        return out

    def _rod_checks(self) -> list[tuple[str | tuple[str | int, ...], str]]:
        out: list[tuple[str | tuple[str | int, ...], str]] = []
        if self.rod is None:
            if self.plant.model == "cosserat":
                out.append((("plant", "model"), "is cosserat, which needs a 'rod' section "
                                                "(backbone material, disks, masses)"))
            return out
        secs = self.rod.sections
        if len(secs) != len(self.geometry.sections):
            out.append((("rod", "sections"), f"must have {len(self.geometry.sections)} items "
                                             f"(one per geometry section), got {len(secs)}"))
            return out
        for i, (rs, gs) in enumerate(zip(secs, self.geometry.sections, strict=True)):
            if rs.length_mm not in (0.0, gs.length_mm):
                out.append((("rod", "sections", i, "length_mm"),
                            f"({rs.length_mm:g}) differs from geometry.sections.{i}.length_mm "
                            f"= {gs.length_mm:g} (leave it out)"))
        if self.rod.tendons:
            out.append((("rod", "tendons"), "is for rod-only files: a full robot's tendons are "
                                            "its cables (geometry holes)"))
        if self.geometry.cable_hole_radius_mm >= self.rod.disk_radius_mm:
            out.append((("rod", "disk_radius_mm"),
                        f"({self.rod.disk_radius_mm:g}) must be larger than "
                        f"geometry.cable_hole_radius_mm = "
                        f"{self.geometry.cable_hole_radius_mm:g}: the cables would run outside "
                        "the disks"))
        return out


def _parse_override(text: str) -> tuple[Path, Any, Span]:
    span = Span(f"--set {text}")
    key, sep, value_text = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise FzError("an override must look like KEY=VALUE", span,
                      hint="for example --set plant.backlash_mm=0.2")
    try:
        value = yaml.safe_load(value_text) if value_text.strip() else None
    except yaml.YAMLError:
        value = value_text
    path: list[str | int] = []
    for part in key.split("."):
        if not part:
            raise FzError(f"empty component in key '{key}'", span)
        path.append(int(part) if part.isdigit() else part)
    return tuple(path), value, span


def apply_overrides(
    raw: Any, overrides: Iterable[str], spans: dict[Path, Span] | None = None
) -> Any:
    """Return a deep copy of ``raw`` with each ``"dotted.key=value"`` applied.

    Intermediate keys must exist (a typo there is reported at once); the last key may be new
    (validation then decides whether it is allowed). When ``spans`` is given, the span of each
    overridden path becomes ``--set KEY=VALUE`` so later validation errors point at it.
    """
    raw = copy.deepcopy(raw)
    for text in overrides:
        path, value, span = _parse_override(text)
        node = raw
        for depth, part in enumerate(path[:-1]):
            here = dotted(path[: depth + 1])
            if isinstance(node, dict) and part in node:
                node = node[part]
            elif isinstance(node, list) and isinstance(part, int):
                if part >= len(node):
                    raise FzError(f"index {part} out of range in '{here}' "
                                  f"({len(node)} items)", span)
                node = node[part]
            else:
                raise FzError(f"unknown key '{here}'", span)
        last = path[-1]
        if isinstance(node, dict):
            node[str(last)] = value
        elif isinstance(node, list) and isinstance(last, int) and last < len(node):
            node[last] = value
        else:
            raise FzError(f"cannot set '{dotted(path)}'", span)
        if spans is not None:
            for p in [p for p in spans if p[: len(path)] == path]:
                del spans[p]
            spans[path] = span
            spans[path + ("<key>",)] = span
    return raw


def robot_from_dict(
    raw: Any, source: str = "<string>", spans: dict[Path, Span] | None = None
) -> RobotConfig:
    """Validate plain data (as from YAML) into a :class:`RobotConfig`."""
    robot = build(RobotConfig, raw, spans or {}, source)
    return _with_source(robot, source)


def _with_source(robot: RobotConfig, source: str) -> RobotConfig:
    from dataclasses import replace

    return replace(robot, source=source)


def _other_model(model: str) -> str:
    return ", ".join(m for m in PLANT_MODELS if m != model)


def model_only_key(key: str | Path, model: str) -> str | None:
    """Why plant model ``model`` does not read ``key`` (dotted or a path), or None if it
    does."""
    parts = [str(p) for p in (key.split(".") if isinstance(key, str) else key)]
    for other, entries in MODEL_ONLY_KEYS.items():
        if other == model:
            continue
        for pattern, why in entries:
            pat = pattern.split(".")
            if len(parts) >= len(pat) and all(
                    q == "*" and p.isdigit() or q == p for q, p in zip(pat, parts, strict=False)):
                return f"only the {other} plant reads it; {why}"
    return None


def check_model_overrides(robot: RobotConfig, overrides: Iterable[str]) -> None:
    """Refuse a ``--set`` of a key that the robot's plant model does not read."""
    for text in overrides:
        path, _value, span = _parse_override(text)
        why = model_only_key(path, robot.plant.model)
        if why is not None:
            model = robot.plant.model
            raise FzError(f"'{dotted(path)}' has no effect with plant.model '{model}': {why}",
                          span, hint=f"drop it, or add --set plant.model={_other_model(model)}")


def load_robot(path: str | FsPath, overrides: Sequence[str] = (),
               model_keys: bool = True) -> RobotConfig:
    """Read, override and validate a robot YAML file. With ``model_keys`` an override of a
    key that the robot's ``plant.model`` does not read is an error (:data:`MODEL_ONLY_KEYS`);
    tools that read such keys themselves (the rod statics) turn it off."""
    filename = str(path)
    raw, spans = read_robot_yaml(path)
    raw = apply_overrides(raw, overrides, spans)
    robot = robot_from_dict(raw, filename, spans)
    if model_keys:
        check_model_overrides(robot, overrides)
    return robot


def load_raw(path: str | FsPath) -> tuple[Any, dict[Path, Span]]:
    """The plain data of a robot file and the span of every value (for tools that edit it)."""
    filename = str(path)
    return load_yaml_with_spans(FsPath(path).read_text(encoding="utf-8"), filename)
