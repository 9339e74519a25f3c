"""The ``rod:`` section of a robot YAML: what the Cosserat-rod plant (``fuzzydsl.sim.cosserat``)
needs beyond the geometry — backbone material and cross-section, disks, masses, tendons.

A robot file either is a full controller robot (``robots/cr3.yaml``: ``geometry``, ``controller``,
``plant``, ``sensor`` and ``rod``; the tendons are then its cables, from the hole pattern) or a
*rod-only* file (``robots/tdcr_demo.yaml``: ``name``, ``rod``, gravity), which only the statics
experiment reads. :func:`load_rod_robot` reads both. Units: mm, N, GPa, kg, deg.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path as FsPath
from typing import Any

from fuzzydsl.robot.schema import build, read_robot_yaml

_POS: dict[str, Any] = {"gt": 0.0}
_NONNEG: dict[str, Any] = {"ge": 0.0}
#: values of ``rod.tendon_termination``
TERMINATIONS = ("continuous", "rod_jump")


@dataclass(frozen=True)
class BackboneConfig:
    """Elastic backbone: a (hollow) circular rod, plus optional parallel stiffness and mass
    (e.g. cr3's silicone payload rod) added to the rod's own."""

    youngs_modulus_gpa: float = field(metadata=_POS)
    outer_radius_mm: float = field(metadata=_POS)
    #: G; 0 (the default) derives it from ``poisson_ratio`` as ``E / (2 (1 + nu))``, so a
    #: study that samples E keeps the material consistent. Give one or the other.
    shear_modulus_gpa: float = field(default=0.0, metadata=_NONNEG)
    poisson_ratio: float = field(default=0.0, metadata={"ge": 0.0, "lt": 0.5})
    inner_radius_mm: float = field(default=0.0, metadata=_NONNEG)
    density_kg_per_m3: float = field(default=0.0, metadata=_NONNEG)
    extra_bending_stiffness_nmm2: float = field(default=0.0, metadata=_NONNEG)
    extra_torsion_stiffness_nmm2: float = field(default=0.0, metadata=_NONNEG)
    extra_mass_kg_per_m: float = field(default=0.0, metadata=_NONNEG)

    def _checks(self) -> list[tuple[str, str]]:
        out: list[tuple[str, str]] = []
        if self.inner_radius_mm >= self.outer_radius_mm:
            out.append(("inner_radius_mm",
                        f"must be less than outer_radius_mm = {self.outer_radius_mm:g}"))
        if self.shear_modulus_gpa > 0.0 and self.poisson_ratio > 0.0:
            out.append(("poisson_ratio", "give either shear_modulus_gpa or poisson_ratio, "
                                         "not both"))
        if self.shear_modulus_gpa == 0.0 and self.poisson_ratio == 0.0:
            out.append(("shear_modulus_gpa", "is not set: give it, or poisson_ratio "
                                             "(G = E / (2 (1 + nu)))"))
        return out

    @property
    def shear_modulus(self) -> float:
        """G in GPa: the given one, or ``E / (2 (1 + nu))``."""
        if self.shear_modulus_gpa > 0.0:
            return self.shear_modulus_gpa
        return self.youngs_modulus_gpa / (2.0 * (1.0 + self.poisson_ratio))

    @property
    def area_mm2(self) -> float:
        """Cross-section area of the rod."""
        return math.pi * (self.outer_radius_mm**2 - self.inner_radius_mm**2)

    @property
    def second_moment_mm4(self) -> float:
        """Area moment of inertia about a diameter."""
        return math.pi / 4.0 * (self.outer_radius_mm**4 - self.inner_radius_mm**4)


@dataclass(frozen=True)
class RodSectionConfig:
    """A section: its length (taken from ``geometry.sections`` when 0 in a full robot file),
    the number of equally spaced disks (the last one at the section's end) and their mass."""

    name: str
    disks: int = field(metadata={"ge": 1})
    length_mm: float = field(default=0.0, metadata=_NONNEG)
    disk_mass_kg: float = field(default=0.0, metadata=_NONNEG)


@dataclass(frozen=True)
class TendonConfig:
    """A tendon through the disks at ``radius_mm`` and ``angle_deg`` (from +X about +Z),
    parallel to the backbone, anchored at the end of section ``end_section`` (0-based)."""

    name: str
    radius_mm: float = field(metadata=_POS)
    angle_deg: float = field(metadata={"ge": -360.0, "le": 360.0})
    end_section: int = field(metadata={"ge": 0})


@dataclass(frozen=True)
class RodConfig:
    """Everything the Cosserat-rod model needs besides the loads."""

    backbone: BackboneConfig
    disk_radius_mm: float = field(metadata=_POS)
    sections: tuple[RodSectionConfig, ...]
    tendons: tuple[TendonConfig, ...] = ()
    #: RK4 steps between two disks (accuracy vs speed; 2 keeps the tip within ~1e-3 mm).
    steps_per_disk: int = field(default=2, metadata={"ge": 1, "le": 50})
    #: Where tendons end at a section's end while others run on: ``continuous`` (default) —
    #: rod and tendons form one body whose internal wrench is continuous, so the tendons
    #: that pass load the rod where their path kinks (the rod's strains jump there);
    #: ``rod_jump`` — the rod's wrench jumps by the ending tendons' force only and the
    #: passing tendons' kink is not applied, as in Rucker & Webster's boundary conditions
    #: and TDCR-Modeling's "CR" model (its reference answers). Both agree within ~1e-5 mm
    #: without torsion or shear; on twisted shapes of tdcr_demo they differ by up to ~1 mm.
    tendon_termination: str = "continuous"

    def _checks(self) -> list[tuple[str, str]]:
        out: list[tuple[str, str]] = []
        if not self.sections:
            out.append(("sections", "must list at least one section"))
        if self.tendon_termination not in TERMINATIONS:
            out.append(("tendon_termination", f"must be one of {', '.join(TERMINATIONS)}, "
                                              f"got '{self.tendon_termination}'"))
        for i, t in enumerate(self.tendons):
            if t.radius_mm >= self.disk_radius_mm:
                out.append((f"tendons.{i}.radius_mm",
                            f"({t.radius_mm:g} mm) puts tendon '{t.name}' outside the disk "
                            f"(disk_radius_mm = {self.disk_radius_mm:g})"))
            if t.end_section >= len(self.sections):
                out.append((f"tendons.{i}.end_section",
                            f"is {t.end_section} but there are only {len(self.sections)} "
                            "sections (0-based)"))
        return out


@dataclass(frozen=True)
class RodRobotConfig:
    """A rod-only robot file (statics only): the rod, its tendons and gravity."""

    name: str
    rod: RodConfig
    description: str = ""
    gravity_m_per_s2: float = field(default=0.0, metadata=_NONNEG)
    gravity_direction: tuple[float, float, float] = (0.0, 0.0, -1.0)
    source: str = field(default="<string>", compare=False, metadata={"internal": True})

    def _checks(self) -> list[tuple[str, str]]:
        out: list[tuple[str, str]] = []
        if not self.rod.tendons:
            out.append(("rod", "a rod-only robot file needs 'rod.tendons'"))
        for i, s in enumerate(self.rod.sections):
            if s.length_mm <= 0.0:
                out.append((f"rod.sections.{i}.length_mm",
                            "must be greater than 0 (a rod-only file has no geometry to take "
                            "it from)"))
        if math.hypot(*self.gravity_direction) == 0.0:
            out.append(("gravity_direction", "must not be the zero vector"))
        return out


def load_rod_robot(path: str | FsPath, overrides: tuple[str, ...] | list[str] = ()) -> Any:
    """A full robot (:class:`~fuzzydsl.robot.config.RobotConfig`, when the file has
    ``geometry``) or a :class:`RodRobotConfig`; overrides as in ``load_robot``."""
    from dataclasses import replace

    from fuzzydsl.robot.config import apply_overrides, load_robot

    filename = str(path)
    raw, spans = read_robot_yaml(path)
    if isinstance(raw, dict) and "geometry" in raw:
        # the statics solve the rod whatever plant.model says: rod keys always apply
        return load_robot(path, list(overrides), model_keys=False)
    raw = apply_overrides(raw, overrides, spans)
    return replace(build(RodRobotConfig, raw, spans, filename), source=filename)
