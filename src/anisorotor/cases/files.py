"""Case files: TOML in SI units, validated on load, written back by :func:`save_case`.

A case names its sections and lists elements, disks and bearings (see
``docs/case-files.md`` for every key and its unit).  Loading goes through
three steps kept apart so that nothing a user gave is lost: the raw TOML
dictionary (where ``--set KEY=VALUE`` overrides apply), the validated
:class:`CaseSpec` (pydantic), and the :class:`~anisorotor.model.rotor.Rotor`.
Every problem is reported as one line ``FILE: KEY: REASON``.
"""

from __future__ import annotations

import difflib
import math
import re
import tomllib
from importlib import resources
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, ValidationError, field_validator, model_validator

from anisorotor.model.damping import Damping
from anisorotor.model.elements import BEARING_COEFFICIENTS, Disk, FlexibleBearing, Material, RigidSupport, ShaftElement
from anisorotor.model.rotor import GRAVITY, Rotor, RotorError
from anisorotor.model.sections import Annulus, Circle, Ellipse, FlattedCircle, GeneralSection, Rectangle
from anisorotor.model.speed_table import SpeedTable
from anisorotor.model.contacts import SLIP_VELOCITY, Contact
from anisorotor.model.cracks import Crack
from anisorotor.model.elements import Layer, PointMass
from anisorotor.model.journal import JOURNAL_KEYS, JournalBearing

__all__ = ["CaseError", "load_case", "load_raw", "save_case", "list_cases", "case_builder",
           "apply_override", "build_rotor", "loads_raw", "raw_builder", "builtin_text", "validate",
           "rotor_to_dict", "dumps_case", "CaseSpec"]


MAX_DIVISIONS = 1000
#: the largest magnitude of any number in a case file (SI units)
MAX_MAGNITUDE = 1e30


class CaseError(ValueError):
    """A case that cannot be read; ``str(err)`` is one line naming file, key and reason."""


# ----------------------------------------------------------------- the schema
class _Strict(BaseModel):
    # strict: a bool or a string where a number is due is an error, not 1.0 or a parsed number (an integer is
    # taken where a float is due; a float is not taken where an integer is due)
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=True)

    @field_validator("*", mode="after")
    @classmethod
    def _finite(cls, value):
        """Every number, and every number of a list, finite and within :data:`MAX_MAGNITUDE`: checked before
        the models' own checks, so that no check computes with an infinity or overflows.
        """
        for v in value if isinstance(value, list) else [value]:
            if isinstance(v, float) and not math.isfinite(v):
                raise ValueError(f"must be a finite number, got {v}")
            if isinstance(v, (int, float)) and not isinstance(v, bool) and abs(v) > MAX_MAGNITUDE:
                raise ValueError("must be at most 1e30 in magnitude (SI units: no rotor comes near it, and beyond "
                                 f"it the arithmetic overflows), got {v:.6g}")
        return value


class MaterialSpec(_Strict):
    young_modulus: float = 210e9  # Pa
    density: float | None = None  # kg/m^3
    shear_modulus: float | None = None  # Pa

    @field_validator("young_modulus", "density", "shear_modulus")
    @classmethod
    def _positive(cls, v):
        if v is not None and math.isfinite(v) and v <= 0:
            raise ValueError(f"must be positive, got {v}")
        return v


SECTION_KEYS = {
    "rectangle": ({"width"}, [{"thickness"}, {"anisotropy"}]),
    "circle": ({"diameter"}, [set(), {"anisotropy"}]),
    "annulus": ({"diameter"}, [set(), {"inner_diameter", "thickness", "anisotropy"}]),
    "ellipse": ({"width", "thickness"}, [set()]),
    "flatted_circle": ({"diameter", "thickness"}, [set()]),
    "general": ({"i_eta", "i_zeta"}, [set()]),
}


class SectionSpec(_Strict):
    shape: Literal["rectangle", "circle", "annulus", "ellipse", "flatted_circle", "general"]
    width: float | None = None  # m
    thickness: float | None = None  # m (rectangle, ellipse; flat spacing of a flatted circle or annulus)
    anisotropy: float | None = None  # mu_W, Eq. 2.142 (rectangle; circle and annulus: flats cut to it)
    diameter: float | None = None  # m (outer)
    inner_diameter: float | None = None  # m, bore of an annulus (0: solid)
    i_eta: float | None = None  # m^4, principal frame
    i_zeta: float | None = None  # m^4
    i_eta_zeta: float | None = None  # m^4
    area: float | None = None  # m^2 (general sections with mass)
    shear_coefficient: float | None = None

    @model_validator(mode="after")
    def _keys(self):
        need, alternatives = SECTION_KEYS[self.shape]
        given = {k for k, v in self if v is not None and k != "shape"}
        for k in sorted(need):
            if k not in given:
                raise ValueError(f"{k}: a {self.shape} section needs '{k}'")
        extra_allowed = set().union(*alternatives) | need | {"area", "shear_coefficient"}
        if self.shape == "general":
            extra_allowed |= {"i_eta_zeta"}
        for k in sorted(given - extra_allowed):
            raise ValueError(f"{k}: not a key of a {self.shape} section (it takes {', '.join(sorted(extra_allowed))})")
        if self.shape == "rectangle":
            chosen = [alt for alt in alternatives if alt <= given]
            if len(chosen) != 1:
                raise ValueError("thickness: a rectangle needs exactly one of 'thickness' or 'anisotropy'")
        if self.shape == "annulus":
            if self.thickness is not None and self.anisotropy is not None:
                raise ValueError("anisotropy: an annulus takes flats by 'thickness' or by 'anisotropy', not both")
            if self.inner_diameter is not None and math.isfinite(self.inner_diameter) and \
                    not 0.0 <= self.inner_diameter < (self.diameter or 0.0):
                raise ValueError(f"inner_diameter: the bore must lie in [0, diameter = {self.diameter}), "
                                 f"got {self.inner_diameter}")
            if self.thickness is not None and math.isfinite(self.thickness) and self.thickness > self.diameter:
                raise ValueError(f"thickness: the flats ({self.thickness}) cannot be further apart than the "
                                 f"diameter ({self.diameter})")
        for k in ("width", "thickness", "diameter", "i_eta", "i_zeta", "area"):
            v = getattr(self, k)
            if v is not None and math.isfinite(v) and v <= 0:
                raise ValueError(f"{k}: must be positive, got {v}")
        if self.anisotropy is not None and not (0.0 <= self.anisotropy < 1.0):
            raise ValueError(f"anisotropy: mu_W must lie in [0, 1), got {self.anisotropy}")
        if self.shape == "flatted_circle" and self.thickness > self.diameter:
            raise ValueError(f"thickness: the flats ({self.thickness}) cannot be further apart than the "
                             f"diameter ({self.diameter})")
        if self.shape == "general" and self.i_eta_zeta is not None and \
                self.i_eta_zeta**2 >= self.i_eta * self.i_zeta:
            raise ValueError("i_eta_zeta: I_eta I_zeta - I_eta_zeta^2 must be positive")
        return self

    def build(self):
        if self.shape == "rectangle":
            if self.anisotropy is not None:
                return Rectangle.from_anisotropy(self.width, self.anisotropy)
            return Rectangle(self.width, self.thickness)
        if self.shape == "circle":
            if self.anisotropy is not None:  # a flatted circle cut to mu_W
                return Annulus.from_anisotropy(self.diameter, 0.0, self.anisotropy)
            return Circle(self.diameter)
        if self.shape == "annulus":
            if self.anisotropy is not None:
                return Annulus.from_anisotropy(self.diameter, self.inner_diameter or 0.0, self.anisotropy)
            return Annulus(self.diameter, self.inner_diameter or 0.0, self.thickness)
        if self.shape == "ellipse":
            return Ellipse(self.width, self.thickness)
        if self.shape == "flatted_circle":
            return FlattedCircle(self.diameter, self.thickness)
        return GeneralSection(self.i_eta, self.i_zeta, self.i_eta_zeta or 0.0, self.area)


class ElementSpec(_Strict):
    length: float  # m
    section: str
    section_right: str | None = None  # a tapered element: the section at its right end
    material: str | None = None  # a key of [materials] (default: the case's [material])
    shear: bool | None = None  # this element's shear deformation (default: [model] shear)
    rotary_inertia: bool | None = None  # this element's rotary inertia (default: [model] rotary_inertia)
    gyroscopic: bool | None = None  # true: the slices' gyroscopic moments without their rotary inertia (ROSS)
    orientation_deg: float | None = None  # deg
    orientation: float | None = None  # rad (written by save_case when degrees would round)
    divisions: int = 1

    @model_validator(mode="after")
    def _check(self):
        if math.isfinite(self.length) and self.length <= 0:
            raise ValueError(f"length: must be positive, got {self.length}")
        if self.orientation is not None and self.orientation_deg is not None:
            raise ValueError("orientation: give 'orientation_deg' or 'orientation' (rad), not both")
        if not 1 <= self.divisions <= MAX_DIVISIONS:
            raise ValueError(f"divisions: must be between 1 and {MAX_DIVISIONS}, got {self.divisions}")
        return self

    @property
    def beta(self) -> float:
        if self.orientation is not None:
            return self.orientation
        return math.radians(self.orientation_deg or 0.0)


class LayerSpec(_Strict):
    """A layer over an element (a sleeve, an impeller hub): on its nodes, of its length, added in parallel."""

    element: int  # index into [[elements]]
    section: str
    section_right: str | None = None  # a tapered layer: the section at its right end
    material: str | None = None  # a key of [materials] (default: the case's [material])
    shear: bool | None = None
    rotary_inertia: bool | None = None
    gyroscopic: bool | None = None
    orientation_deg: float | None = None  # deg
    orientation: float | None = None  # rad

    @model_validator(mode="after")
    def _check(self):
        if self.orientation is not None and self.orientation_deg is not None:
            raise ValueError("orientation: give 'orientation_deg' or 'orientation' (rad), not both")
        return self

    @property
    def beta(self) -> float:
        if self.orientation is not None:
            return self.orientation
        return math.radians(self.orientation_deg or 0.0)


class BladesSpec(_Strict):
    """Rigid slender blades on a hub (elements.Disk.bladed): two make the disk asymmetric."""

    count: int
    mass: float  # kg, each blade
    root_radius: float = 0.0  # m
    tip_radius: float  # m

    @model_validator(mode="after")
    def _check(self):
        if self.count < 1:
            raise ValueError(f"count: need at least one blade, got {self.count}")
        if not (math.isfinite(self.mass) and self.mass > 0):
            raise ValueError(f"mass: must be positive, got {self.mass}")
        if not (math.isfinite(self.tip_radius) and 0 <= self.root_radius < self.tip_radius):
            raise ValueError(f"tip_radius: need 0 <= root_radius < tip_radius, got {self.root_radius} and "
                             f"{self.tip_radius}")
        return self


class DiskSpec(_Strict):
    node: int
    mass: float  # kg (with blades: the hub's)
    polar_inertia: float = 0.0  # kg m^2
    inertia_ratio: float | None = None  # Theta_p / Theta_a
    axial_inertia: float | None = None  # kg m^2, a round disk
    axial_inertia_z: float | None = None  # kg m^2, an asymmetric disk: about its principal axis zeta*
    axial_inertia_y: float | None = None  # kg m^2, ... and about eta*
    principal_angle_deg: float | None = None  # deg, zeta* from the rotating zeta axis
    principal_angle: float | None = None  # rad
    blades: BladesSpec | None = None
    eccentricity: float = 0.0  # m
    eccentricity_angle_deg: float | None = None  # deg
    eccentricity_angle: float | None = None  # rad
    clearance: float | None = None  # m, radial clearance of a safety bearing around the disk

    @model_validator(mode="after")
    def _check(self):
        if self.clearance is not None and not (math.isfinite(self.clearance) and self.clearance > 0):
            raise ValueError(f"clearance: must be a positive length in m, got {self.clearance}")
        if math.isfinite(self.mass) and self.mass <= 0:
            raise ValueError(f"mass: must be positive, got {self.mass}")
        for k in ("polar_inertia", "eccentricity", "axial_inertia", "axial_inertia_z", "axial_inertia_y"):
            v = getattr(self, k)
            if v is not None and math.isfinite(v) and v < 0:
                raise ValueError(f"{k}: must not be negative, got {v}")
        pair = (self.axial_inertia_z is not None, self.axial_inertia_y is not None)
        if any(pair) and not all(pair):
            raise ValueError(f"{'axial_inertia_y' if pair[0] else 'axial_inertia_z'}: an asymmetric disk needs "
                             "both 'axial_inertia_z' and 'axial_inertia_y'")
        given = [k for k in ("inertia_ratio", "axial_inertia", "axial_inertia_z") if getattr(self, k) is not None]
        if len(given) > 1:
            raise ValueError(f"{given[0]}: give one of 'inertia_ratio', 'axial_inertia' or the pair "
                             "'axial_inertia_z'/'axial_inertia_y', not several")
        if self.inertia_ratio is not None and not (self.inertia_ratio > 0):
            raise ValueError(f"inertia_ratio: must be positive, got {self.inertia_ratio}")
        for base in ("eccentricity_angle", "principal_angle"):
            if getattr(self, base) is not None and getattr(self, base + "_deg") is not None:
                raise ValueError(f"{base}: give it in degrees or radians, not both")
        return self

    @staticmethod
    def _angle(rad, deg) -> float:
        return rad if rad is not None else math.radians(deg or 0.0)

    def build(self) -> Disk:
        ecc: dict = dict(eccentricity=self.eccentricity, clearance=self.clearance,
                         eccentricity_angle=self._angle(self.eccentricity_angle, self.eccentricity_angle_deg))
        angle = self._angle(self.principal_angle, self.principal_angle_deg)
        ta: float | None
        ty: float | None = None
        if self.axial_inertia_z is not None:
            ta, ty = self.axial_inertia_z, self.axial_inertia_y
        else:
            ta = self.axial_inertia if self.axial_inertia is not None else (
                self.polar_inertia / self.inertia_ratio if self.inertia_ratio else None)
        if self.blades is not None:
            b = self.blades
            return Disk.bladed(self.node, self.mass, self.polar_inertia, b.count, b.mass, b.root_radius,
                               b.tip_radius, hub_axial_inertia=ta, principal_angle=angle, **ecc)
        return Disk(self.node, self.mass, self.polar_inertia, ta or 0.0, axial_inertia_y=ty, principal_angle=angle,
                    **ecc)


_PEDESTAL_KEYS = ("pedestal_mass", "support_stiffness_z", "support_stiffness_y", "support_damping_z",
                  "support_damping_y")
#: a bearing coefficient in a case file: a number, or a list over the bearing's ``speeds``
Coefficient = float | list[float]


class BearingSpec(_Strict):
    node: int
    kind: Literal["rigid", "pinned", "clamped", "flexible", "journal"] = "rigid"
    # N/m and N s/m on the fixed-frame pair (z, y); force -K q - C q' (elements.FlexibleBearing)
    stiffness_z: Coefficient | None = None
    stiffness_y: Coefficient | None = None
    stiffness_zy: Coefficient = 0.0
    stiffness_yz: Coefficient = 0.0
    damping_z: Coefficient = 0.0
    damping_y: Coefficient = 0.0
    damping_zy: Coefficient = 0.0
    damping_yz: Coefficient = 0.0
    speeds: list[float] | None = None  # rad/s, ascending: the table of the coefficients given as lists
    mass: float = 0.0  # kg, a housing moving with the node
    pedestal_mass: float = 0.0  # kg: a pedestal on its own coordinates, between the bearing and the ground
    support_stiffness_z: float = 0.0  # N/m, pedestal to ground
    support_stiffness_y: float = 0.0  # N/m
    support_damping_z: float = 0.0  # N s/m
    support_damping_y: float = 0.0  # N s/m
    # journal: a short plain journal bearing's nonlinear film (model.journal.JournalBearing)
    diameter: float | None = None  # m
    length: float | None = None  # m
    clearance: float | None = None  # m, radial
    viscosity: float | None = None  # Pa s
    load: float | None = None  # N along +z; default: the rotor's weight on its two bearings

    @model_validator(mode="after")
    def _check(self):
        given = {k: getattr(self, k) for k in BEARING_COEFFICIENTS + _PEDESTAL_KEYS}
        journal = {k: getattr(self, k) for k in JOURNAL_KEYS + ("load",)}
        if self.kind != "journal":
            extra = [k for k, v in journal.items() if v is not None]
            if extra:
                raise ValueError(f"{extra[0]}: a {self.kind} bearing takes no '{extra[0]}' (it is a journal "
                                 "bearing's: kind = \"journal\")")
        else:
            extra = [k for k, v in given.items() if v not in (None, 0.0)] + (["speeds"] if self.speeds else [])
            if extra:
                raise ValueError(f"{extra[0]}: a journal bearing's coefficients come from its film (diameter, "
                                 "length, clearance, viscosity); it takes no coefficients")
            for k in JOURNAL_KEYS:
                if journal[k] is None:
                    raise ValueError(f"{k}: a journal bearing needs '{k}' ({'Pa s' if k == 'viscosity' else 'm'})")
            self.build()  # the bearing checks its values ("key: reason")
            return self
        if self.kind != "flexible":
            extra = [k for k, v in given.items() if v not in (None, 0.0)] + (["speeds"] if self.speeds else [])
            if extra:
                raise ValueError(f"{extra[0]}: a {self.kind} bearing takes no coefficients (use kind = \"flexible\")")
            return self
        for k in ("stiffness_z", "stiffness_y"):
            if given[k] is None:
                raise ValueError(f"{k}: a flexible bearing needs '{k}' (N/m)")
        tabulated = [k for k, v in given.items() if isinstance(v, list)]
        if tabulated and self.speeds is None:
            raise ValueError(f"speeds: '{tabulated[0]}' is a list, so the bearing needs 'speeds' (rad/s), "
                             "one per value")
        if self.speeds is not None and not tabulated:
            raise ValueError("speeds: given, but no coefficient is a list over them")
        self.build()  # the bearing checks its coefficients and the table ("key: reason")
        return self

    def build(self):
        if self.kind == "journal":
            return JournalBearing(self.node, **{k: getattr(self, k) for k in JOURNAL_KEYS}, load=self.load,
                                  mass=self.mass)
        if self.kind != "flexible":
            return RigidSupport(self.node, "clamped" if self.kind == "clamped" else "pinned")
        given = {k: getattr(self, k) for k in BEARING_COEFFICIENTS}
        table = tuple((k, tuple(v)) for k, v in given.items() if isinstance(v, list))
        consts = {k: (v[0] if v else 0.0) if isinstance(v, list) else v for k, v in given.items()}
        return FlexibleBearing(self.node, mass=self.mass, table=SpeedTable(tuple(self.speeds or ()), table)
                               if table else None, **consts, **{k: getattr(self, k) for k in _PEDESTAL_KEYS})


class DampingSpec(_Strict):
    internal_ratio: float | None = None  # D_i
    internal_alpha_m: float | None = None  # 1/s
    internal_alpha_c: float | None = None  # s
    external_ratio: float | None = None  # D_a
    external_coefficient: float | None = None  # N s/m

    @model_validator(mode="after")
    def _check(self):
        for k, v in self:
            if v is not None and math.isfinite(v) and v < 0:
                raise ValueError(f"{k}: must not be negative, got {v}")
        if self.internal_ratio is not None and (self.internal_alpha_m is not None or self.internal_alpha_c is not None):
            raise ValueError("internal_ratio: give 'internal_ratio' or the Rayleigh pair, not both")
        if self.external_ratio is not None and self.external_coefficient is not None:
            raise ValueError("external_ratio: give 'external_ratio' or 'external_coefficient', not both")
        return self


class PointMassSpec(_Strict):
    node: int
    mass: float  # kg

    @model_validator(mode="after")
    def _check(self):
        if math.isfinite(self.mass) and self.mass <= 0:
            raise ValueError(f"mass: must be positive, got {self.mass}")
        return self


class CrackSpec(_Strict):
    element: int  # the case element it is on
    depth: float  # a / D, 0 .. 0.5
    position: float = 0.5  # along the element, fraction of its length from its left node
    angle_deg: float | None = None  # deg, the mouth's direction from zeta (rotating frame)
    angle: float | None = None  # rad
    breathing: Literal["mayes", "gasch", "open", "response"] = "mayes"
    tension_deg: float | None = None  # deg, the tension side of the sag from z (fixed frame); default 0
    tension: float | None = None  # rad
    poisson: float | None = None  # Poisson's ratio; default from the element's material

    @model_validator(mode="after")
    def _check(self):
        for base in ("angle", "tension"):
            if getattr(self, base) is not None and getattr(self, base + "_deg") is not None:
                raise ValueError(f"{base}: give it in degrees or radians, not both")
        return self

    def build(self):
        return Crack(self.element, self.depth, self.position, DiskSpec._angle(self.angle, self.angle_deg),
                     self.breathing, DiskSpec._angle(self.tension, self.tension_deg), self.poisson)


class ContactSpec(_Strict):
    node: int
    clearance: float  # m, radial clearance of the stator ring around the undeflected axis
    stiffness: float  # N/m, contact stiffness
    damping: float = 0.0  # N s/m, contact damping (it only pushes)
    friction: float = 0.0  # Coulomb friction coefficient
    radius: float = 0.0  # m, radius of the rotor surface that slides on the stator (needed with friction)
    slip_velocity: float = SLIP_VELOCITY  # m/s, regularization of the Coulomb friction

    def build(self) -> Contact:
        return Contact(**self.model_dump())


class ModelSpec(_Strict):
    shaft: Literal["massless", "distributed"] = "massless"
    shear: bool = False
    rotary_inertia: bool = True
    mass_matrix: Literal["consistent", "lumped"] = "consistent"
    modes: int | None = None  # modal reduction to this many modes (None: keep all DOFs)
    taper: Literal["shapes", "flexibility"] = "shapes"  # tapered elements' stiffness (ROSS's, or exact static)

    @field_validator("modes")
    @classmethod
    def _modes(cls, v):
        if v is not None and v < 1:
            raise ValueError(f"must be at least 1, got {v}")
        return v


class CaseSpec(_Strict):
    name: str = ""
    description: str = ""
    reference: str = ""
    gravity: float = GRAVITY  # m/s^2, along +z
    material: MaterialSpec = MaterialSpec()
    materials: dict[str, MaterialSpec] = {}  # named materials that elements choose by 'material'
    sections: dict[str, SectionSpec]
    elements: list[ElementSpec]
    disks: list[DiskSpec] = []
    bearings: list[BearingSpec]
    point_masses: list[PointMassSpec] = []
    cracks: list[CrackSpec] = []
    layers: list[LayerSpec] = []  # layered elements: sleeves and hubs over [[elements]]
    contacts: list[ContactSpec] = []  # stator contacts (safety bearings, seals): the time simulation's
    damping: DampingSpec = DampingSpec()
    model: ModelSpec = ModelSpec()

    @model_validator(mode="after")
    def _refs(self):
        for k, e in enumerate(self.elements):
            if e.section not in self.sections:
                hint = difflib.get_close_matches(e.section, list(self.sections), n=1)
                more = f" (did you mean {hint[0]!r}?)" if hint else f" (defined: {', '.join(self.sections)})"
                raise ValueError(f"elements.{k}.section: unknown section {e.section!r}{more}")
            for key, table in (("section_right", self.sections), ("material", self.materials)):
                name = getattr(e, key)
                if name is not None and name not in table:
                    hint = difflib.get_close_matches(name, list(table), n=1)
                    more = f" (did you mean {hint[0]!r}?)" if hint else f" (defined: {', '.join(table) or 'none'})"
                    raise ValueError(f"elements.{k}.{key}: unknown {'section' if key != 'material' else key} "
                                     f"{name!r}{more}")
            if e.section_right is not None and \
                    self.sections[e.section_right].shape != self.sections[e.section].shape:
                raise ValueError(f"elements.{k}.section_right: a tapered element joins two sections of one shape, "
                                 f"got {self.sections[e.section].shape} and {self.sections[e.section_right].shape}")
        for k, layer in enumerate(self.layers):
            _layer_refs(self, k, layer)
        if not self.elements:
            raise ValueError("elements: a rotor needs at least one shaft element")
        if not self.bearings:
            raise ValueError("bearings: a rotor needs bearings")
        return self


def _layer_refs(spec: CaseSpec, k: int, layer: LayerSpec) -> None:
    """Layer ``k`` names an element of the shaft, sections and a material the case defines."""
    if not 0 <= layer.element < len(spec.elements):
        raise ValueError(f"layers.{k}.element: element {layer.element} does not exist (the shaft has elements "
                         f"0..{len(spec.elements) - 1})")
    for key, table in (("section", spec.sections), ("section_right", spec.sections), ("material", spec.materials)):
        name = getattr(layer, key)
        if name is not None and name not in table:
            hint = difflib.get_close_matches(name, list(table), n=1)
            more = f" (did you mean {hint[0]!r}?)" if hint else f" (defined: {', '.join(table) or 'none'})"
            raise ValueError(f"layers.{k}.{key}: unknown {'material' if key == 'material' else 'section'} "
                             f"{name!r}{more}")
    shapes = [spec.sections[n].shape for n in (layer.section, layer.section_right) if n is not None]
    if len(set(shapes)) > 1:
        raise ValueError(f"layers.{k}.section_right: a tapered layer joins two sections of one shape, got "
                         f"{shapes[0]} and {shapes[1]}")


# --------------------------------------------------------------------- errors
#: pydantic's name of a union member in an error's location ("stiffness_z.float"): not a key of the case
_MEMBER = re.compile(r"^(float|int|str|bool|list\[.*\]|dict\[.*\]|function-.*)$")


def _rank(e) -> int:
    """Which of pydantic's errors to report: an unknown key first (a misspelt key is also reported missing
    under its right name; the misspelling is what the user wrote), then the error of the union member that
    matches the input's kind (a list's bad item, not "a list is not a number").
    """
    if e["type"] == "extra_forbidden":
        return 0
    member = next((p for p in e["loc"] if isinstance(p, str) and _MEMBER.match(p)), None)
    if member is not None and ((not member.startswith("list") and isinstance(e.get("input"), list))
                               or (member.startswith("list") and e["type"] == "list_type")):
        return 2
    return 1


def _format_validation(err: ValidationError, raw: dict) -> str:
    e = min(err.errors(), key=_rank)  # min keeps the first of equal rank
    loc = [str(p) for p in e["loc"] if not (isinstance(p, str) and _MEMBER.match(p))]
    msg = e["msg"]
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, "):]
        # our validators lead their message with the key inside the object
        head, sep, rest = msg.partition(": ")
        if sep and " " not in head and head.replace("_", "").replace(".", "").isalnum():
            loc = loc + head.split(".")  # a dotted key ("elements.0.section") is its parts, each shown bare
            msg = rest
    if e["type"] == "extra_forbidden":
        key = loc[-1]
        allowed = _allowed_keys(loc[:-1], raw)
        hint = difflib.get_close_matches(key, allowed, n=1)
        msg = "unknown key" + (f" (did you mean {hint[0]!r}?)" if hint else "")
    elif e["type"] == "missing":
        msg = "missing required key"
    elif e["type"] in ("float_parsing", "float_type", "int_parsing", "int_type", "string_type", "bool_type",
                       "dict_type", "list_type", "model_type", "int_from_float"):
        msg = f"{msg[:1].lower()}{msg[1:]} (got {e.get('input')!r})"
    elif e["type"] == "literal_error":
        msg = f"{msg} (got {e.get('input')!r})"
    where = ".".join(p if re.fullmatch(r"[\w-]+", p) else repr(p) for p in loc)  # a key "" or "a b" quoted
    return f"{where or '(top level)'}: {msg}"


def _allowed_keys(loc, raw) -> list[str]:
    models: dict[str, type[BaseModel]] = {
        "": CaseSpec, "material": MaterialSpec, "materials": MaterialSpec, "sections": SectionSpec,
        "elements": ElementSpec,
        "disks": DiskSpec, "bearings": BearingSpec, "damping": DampingSpec, "model": ModelSpec,
        "point_masses": PointMassSpec, "cracks": CrackSpec, "layers": LayerSpec, "contacts": ContactSpec}
    top = loc[0] if loc else ""
    model = BladesSpec if top == "disks" and "blades" in loc else models.get(top, CaseSpec)
    return list(model.model_fields)


# ------------------------------------------------------------------- loading
def _cases_dir():
    return resources.files("anisorotor") / "cases"


def _case_names() -> list[str]:
    """The built-in case names, sorted (from the file names: nothing parsed)."""
    return [n[:-5] for n in sorted(p.name for p in _cases_dir().iterdir()) if n.endswith(".toml")]


def list_cases() -> dict[str, str]:
    """Built-in case names with their one-line description."""
    out = {}
    for name in _case_names():
        raw = tomllib.loads((_cases_dir() / f"{name}.toml").read_text())
        out[name] = raw.get("description", raw.get("name", ""))
    return out


def resolve_case(case) -> tuple[str, str]:
    """(label, TOML text) of a built-in name or a path."""
    p = Path(str(case))
    if p.suffix == ".toml" or p.exists():
        if not p.exists():
            raise CaseError(f"{case}: no such file")
        if p.is_dir():
            raise CaseError(f"{case}: is a directory, not a case file")
        try:
            return str(p), p.read_text(encoding="utf-8")
        except UnicodeDecodeError as exc:
            raise CaseError(f"{case}: not a text file (a case file is TOML, UTF-8 text; byte {exc.start} is "
                            f"{exc.object[exc.start:exc.start + 1]!r})") from None
    return str(case), builtin_text(str(case), "no such file or built-in case")


def builtin_text(name: str, what: str = "no such built-in case") -> str:
    """The TOML text of the built-in case ``name`` (one of :func:`list_cases`; never a path)."""
    cases = _case_names()  # every case file parsed to look one name up cost 40 ms a load
    if name in cases:
        return (_cases_dir() / f"{name}.toml").read_text()
    hint = difflib.get_close_matches(name, list(cases), n=1)
    raise CaseError(f"{name}: {what}" + (f" (did you mean {hint[0]!r}?)" if hint else " (see 'anisorotor cases')"))


def load_raw(case) -> tuple[str, dict]:
    """(label, raw TOML dict) of a case name or file."""
    label, text = resolve_case(case)
    return label, loads_raw(text, label)


def loads_raw(text: str, label: str = "case") -> dict:
    """The raw TOML dictionary of a case file's text (TOML only: nothing else is parsed or run).

    Examples
    --------
    >>> loads_raw('gravity = 0.0')
    {'gravity': 0.0}
    """
    if not text.strip():
        raise CaseError(f"{label}: the file is empty")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{label}: invalid TOML: {exc}") from None


def _parse_value(text: str):
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


#: the tables of named tables: a dotted key through one of them names an entry that must exist
_NAMED = {"sections": "section", "materials": "material"}


def key_value(key: str, value: float) -> str:
    """``KEY=VALUE`` of a varied or sampled value for :func:`apply_override`: a whole number as an integer, so
    that an integer key (``disks.0.node``, ``elements.0.divisions``) takes it under the strict schema, as a
    float key does.

    Examples
    --------
    >>> key_value("disks.0.node", 2.0), key_value("sections.flat.anisotropy", 0.25)
    ('disks.0.node=2', 'sections.flat.anisotropy=0.25')
    """
    v = float(value)
    return f"{key}={int(v)}" if v.is_integer() and abs(v) < 2**53 else f"{key}={v!r}"


def apply_override(raw: dict, assignment: str, option: str = "--set") -> dict:
    """Apply ``KEY=VALUE`` (dotted path, list indices as numbers) to a copy of ``raw``.

    The copy is new along ``KEY``'s path (every table and list on it), and shares the rest with
    ``raw``: neither is changed by the other, as long as neither is changed in place.  A missing table
    on the path is made (``damping.internal_ratio`` in a case without ``[damping]``), except an entry of
    ``sections`` or ``materials``: a key through a section the case does not have is refused, naming it.
    Errors name ``option`` (``--set``, or ``--vary`` for the key of a chart).

    Examples
    --------
    >>> apply_override({"elements": [{"length": 1.0}]}, "elements.0.length=0.5")
    {'elements': [{'length': 0.5}]}
    """
    key, sep, value = assignment.partition("=")
    key = key.strip()
    if not sep or not key or any(not part for part in key.split(".")):
        raise CaseError(f"{option}: expected KEY=VALUE with a dotted KEY, got {assignment!r}")
    out = _fresh(raw)
    parts = key.split(".")
    node = out
    for depth, part in enumerate(parts):
        last = depth == len(parts) - 1
        where = ".".join(parts[: depth + 1])
        if isinstance(node, list):
            if not part.isdigit():
                raise CaseError(f"{option} {key}: {'.'.join(parts[:depth]) or key} is a list; "
                                f"expected an index, got {part!r}")
            idx = int(part)
            if idx >= len(node):
                raise CaseError(f"{option} {key}: no item {idx} in {'.'.join(parts[:depth])} (it has {len(node)})")
            if last:
                node[idx] = _parse_value(value)
            else:
                node[idx] = _fresh(node[idx])
                node = node[idx]
        elif isinstance(node, dict):
            if depth == 0 and part in _ARRAYS and not last and not isinstance(node.get(part), list):
                raise CaseError(f"{option} {key}: the case has no {part} (a list of tables, [[{part}]] in the file)")
            if depth == 1 and parts[0] in _NAMED and part not in node:
                names = [str(n) for n in node]
                hint = difflib.get_close_matches(part, names, n=1)
                raise CaseError(f"{option} {key}: {where}: the case has no {_NAMED[parts[0]]} {part!r}"
                                + (f" (did you mean {hint[0]!r}?)" if hint else
                                   f" (it has: {', '.join(names) or 'none'})"))
            if last:
                node[part] = _parse_value(value)
            else:
                node[part] = _fresh(node[part]) if part in node else {}
                node = node[part]
                if not isinstance(node, (dict, list)):
                    raise CaseError(f"{option} {key}: {where} is a value, not a table")
        else:
            raise CaseError(f"{option} {key}: {where} is a value, not a table")
    return out


def _fresh(node):
    """A new table or list with the same items (anything else as it is)."""
    return dict(node) if isinstance(node, dict) else list(node) if isinstance(node, list) else node


def validate(raw: dict, label: str = "case") -> CaseSpec:
    try:
        return CaseSpec.model_validate(raw)
    except ValidationError as exc:
        raise CaseError(f"{label}: {_format_validation(exc, raw)}") from None


def build_rotor(spec: CaseSpec, label: str = "case") -> Rotor:
    """The :class:`Rotor` of a validated case."""
    def material(m: MaterialSpec) -> Material:
        return Material(m.young_modulus, m.density, m.shear_modulus)

    mats = {name: material(m) for name, m in spec.materials.items()}
    mat = material(spec.material)
    try:
        sections = {name: s.build() for name, s in spec.sections.items()}
    except ValueError as exc:
        raise CaseError(f"{label}: sections: {exc}") from None
    elements = [ShaftElement(e.length, sections[e.section], e.beta, mats.get(e.material or "", mat),
                             shear_coefficient=spec.sections[e.section].shear_coefficient,
                             section_right=sections[e.section_right] if e.section_right else None,
                             shear=e.shear, rotary_inertia=e.rotary_inertia, gyroscopic=e.gyroscopic)
                for e in spec.elements]
    layers = [Layer(la.element, ShaftElement(spec.elements[la.element].length, sections[la.section], la.beta,
                                             mats.get(la.material or "", mat),
                                             shear_coefficient=spec.sections[la.section].shear_coefficient,
                                             section_right=sections[la.section_right] if la.section_right else None,
                                             shear=la.shear, rotary_inertia=la.rotary_inertia,
                                             gyroscopic=la.gyroscopic))
              for la in spec.layers]
    damping = Damping(**spec.damping.model_dump())

    cracks = []
    for k, c in enumerate(spec.cracks):
        try:
            cracks.append(c.build())
        except ValueError as exc:  # Crack names the key: "depth: ..."
            raise CaseError(f"{label}: cracks.{k}.{exc}") from None
    try:
        rotor = Rotor(cracks=cracks, elements=elements, layers=layers, disks=[d.build() for d in spec.disks],
                      bearings=[b.build() for b in spec.bearings], damping=damping, gravity=spec.gravity,
                      name=spec.name, point_masses=[PointMass(p.node, p.mass) for p in spec.point_masses],
                      contacts=[c.build() for c in spec.contacts],
                      model=spec.model.model_dump() | {"divisions": [e.divisions for e in spec.elements]})
    except RotorError as exc:
        raise CaseError(f"{label}: {exc}") from None
    if rotor.shaft_model == "massless" and not (rotor.disks or rotor.point_masses or any(
            b.mass or b.pedestal_mass for b in spec.bearings)):
        raise CaseError(f"{label}: disks: a massless shaft with no disk, point mass or bearing mass has no inertia, "
                        "so no motion to analyse; give it disks (or [model] shaft = \"distributed\" with a density)")
    _check_arithmetic(rotor, spec, label)
    return rotor


def _check_arithmetic(rotor: Rotor, spec: CaseSpec, label: str) -> None:
    """Refuse a case whose numbers, each within :data:`MAX_MAGNITUDE`, still combine to an element stiffness
    out of floating-point range (a length of 1e-300 m: 1/L^3 overflows), naming the element.
    """
    taper = spec.model.taper
    for k, e in enumerate(rotor.elements):
        try:
            with np.errstate(all="ignore"):
                ok = bool(np.all(np.isfinite(e.stiffness(taper))))
        except (OverflowError, ZeroDivisionError):
            ok = False
        if not ok:
            raise CaseError(f"{label}: elements.{k}.length: the element's stiffness is out of floating-point range "
                            f"(length {e.length:.3g} m, section {spec.elements[k].section!r}): a length or a "
                            "section far outside any rotor's")


def load_case(case, overrides=()) -> Rotor:
    """Load a built-in case by name or a TOML file, with optional ``KEY=VALUE`` overrides.

    Examples
    --------
    >>> rotor = load_case("model3", ["sections.flat.anisotropy=0.5"])
    >>> round(rotor.elements[0].section.anisotropy, 12)
    0.5
    """
    label, raw = load_raw(case)
    for o in overrides:
        raw = apply_override(raw, o)
    return build_rotor(validate(raw, label), label)


def case_builder(case, key: str, overrides=(), option: str = "--vary"):
    """A function ``value -> Rotor`` that sets ``key`` of a case: for stability charts (a wrong key is
    refused naming ``option``).
    """
    label, raw = load_raw(case)
    for o in overrides:
        raw = apply_override(raw, o)
    return raw_builder(raw, key, label, option)


def raw_builder(raw: dict, key: str, label: str = "case", option: str = "--vary"):
    """A function ``value -> Rotor`` that sets ``key`` of the raw case dictionary ``raw`` (validated first);
    a key that does not lead to a value is refused naming ``option``.
    """
    validate(raw, label)

    def build(value):
        return build_rotor(validate(apply_override(raw, key_value(key, value), option), label), label)

    return build


# -------------------------------------------------------------------- saving
def _deg_or_rad(value: float, key: str) -> dict:
    deg = math.degrees(value)
    for cand in (round(deg, 12), deg):
        if math.radians(cand) == value:
            return {f"{key}_deg": cand}
    return {key: value}


def rotor_to_dict(rotor: Rotor) -> dict:
    """The case dictionary of a Rotor; ``build_rotor(validate(rotor_to_dict(r))) == r``."""
    sections: dict[str, dict] = {}
    names: dict[str, str] = {}

    def name_of(section, shear_coefficient) -> str:
        key = repr((section, shear_coefficient))
        if key not in names:
            names[key] = f"section{len(names)}"
            sections[names[key]] = section.to_dict()
            if shear_coefficient is not None:
                sections[names[key]]["shear_coefficient"] = shear_coefficient
        return names[key]

    def material_dict(mat: Material) -> dict:
        out = {"young_modulus": mat.young_modulus}
        if mat.density is not None:
            out["density"] = mat.density
        if mat.shear_modulus is not None:
            out["shear_modulus"] = mat.shear_modulus
        return out

    shafts = rotor.elements + [layer.shaft for layer in rotor.layers]
    mats = list(dict.fromkeys(e.material for e in shafts))
    out: dict = {"name": rotor.name, "gravity": rotor.gravity, "material": material_dict(mats[0]),
                 "sections": sections, "elements": [], "disks": [], "bearings": []}
    if len(mats) > 1:  # several materials: each element names its own
        out["materials"] = {f"material{k}": material_dict(m) for k, m in enumerate(mats)}
    def shaft_dict(e) -> dict:
        el = {"section": name_of(e.section, e.shear_coefficient)}
        if e.tapered:
            el["section_right"] = name_of(e.section_right, e.shear_coefficient)
        if len(mats) > 1:
            el["material"] = f"material{mats.index(e.material)}"
        for key in ("shear", "rotary_inertia", "gyroscopic"):
            if getattr(e, key) is not None:
                el[key] = getattr(e, key)
        return el | _deg_or_rad(e.orientation, "orientation")

    out["elements"] = [{"length": e.length} | shaft_dict(e) for e in rotor.elements]
    if rotor.layers:
        out["layers"] = [{"element": int(layer.element)} | shaft_dict(layer.shaft) for layer in rotor.layers]
    for d in rotor.disks:
        inertia = {"axial_inertia": d.axial_inertia} if d.is_round else {
            "axial_inertia_z": d.axial_inertia, "axial_inertia_y": d.axial_inertia_y,
            **_deg_or_rad(d.principal_angle, "principal_angle")}
        out["disks"].append({"node": d.node, "mass": d.mass, "polar_inertia": d.polar_inertia,
                             **inertia, "eccentricity": d.eccentricity,
                             **_deg_or_rad(d.eccentricity_angle, "eccentricity_angle"),
                             **({"clearance": d.clearance} if d.clearance is not None else {})})
    for b in rotor.bearings:
        if isinstance(b, FlexibleBearing):
            out["bearings"].append(_bearing_dict(b))
        elif isinstance(b, JournalBearing):
            out["bearings"].append({"node": b.node, "kind": "journal", **b.geometry, "mass": b.mass,
                                    **({"load": b.load} if b.load is not None else {})})
        else:
            out["bearings"].append({"node": b.node, "kind": "rigid" if b.kind == "pinned" else "clamped"})
    if rotor.point_masses:
        out["point_masses"] = [{"node": p.node, "mass": p.mass} for p in rotor.point_masses]
    if rotor.cracks:
        out["cracks"] = [{"element": c.element, "depth": c.depth, "position": c.position,
                          **_deg_or_rad(c.angle, "angle"), "breathing": c.breathing,
                          **_deg_or_rad(c.tension, "tension"),
                          **({"poisson": c.poisson} if c.poisson is not None else {})} for c in rotor.cracks]
    if rotor.contacts:
        out["contacts"] = [dict(vars(c)) for c in rotor.contacts]
    dmp = rotor.damping.to_dict()
    if dmp:
        out["damping"] = dmp
    defaults = ModelSpec().model_dump()
    model = {k: v for k, v in rotor.model.items() if k != "divisions" and defaults.get(k) != v}
    if model:  # only what differs from the default model: a Rotor built in Python has none
        out["model"] = model
    for el, div in zip(out["elements"], rotor.model.get("divisions", [])):
        if div != 1:
            el["divisions"] = div
    return out


def _bearing_dict(b: FlexibleBearing) -> dict:
    """A flexible bearing as case-file keys: direct terms always, cross terms where non-zero, tables as lists."""
    out: dict = {"node": b.node, "kind": "flexible"}
    tab = dict(b.table.values) if b.table is not None else {}
    for k in BEARING_COEFFICIENTS:
        v = list(tab[k]) if k in tab else getattr(b, k)
        if k in tab or k in ("stiffness_z", "stiffness_y", "damping_z", "damping_y") or v != 0.0:
            out[k] = v
    if b.table is not None:
        out["speeds"] = list(b.table.speeds)
    out["mass"] = b.mass
    if b.has_pedestal:
        out.update({k: getattr(b, k) for k in _PEDESTAL_KEYS})
    return out


_TABLES = ("material", "materials", "damping", "model")
_ARRAYS = ("elements", "layers", "disks", "bearings", "point_masses", "cracks", "contacts")


def dumps_case(data: dict) -> str:
    """TOML text of a case dictionary in the layout of the docs: scalars first, then
    ``[material]``, ``[sections.NAME]``, ``[[elements]]``, ``[[disks]]``, ``[[bearings]]``, ...
    Values are written by tomli_w, so floats keep every digit and ``loads(dumps(d)) == d``.
    """
    import tomli_w

    def kv(d):
        return "".join(tomli_w.dumps({k: v}) for k, v in d.items())

    known = set(_TABLES) | set(_ARRAYS) | {"sections"}
    parts = [kv({k: v for k, v in data.items() if k not in known})]
    if "material" in data:
        parts.append("[material]\n" + kv(data["material"]))
    for name, mat in data.get("materials", {}).items():
        parts.append(f"[materials.{tomli_w.dumps({name: 0}).split(' =')[0]}]\n" + kv(mat))
    for name, sec in data.get("sections", {}).items():
        parts.append(f"[sections.{tomli_w.dumps({name: 0}).split(' =')[0]}]\n" + kv(sec))
    for key in _ARRAYS:
        for item in data.get(key, []):
            parts.append(f"[[{key}]]\n" + kv(item))
    for key in ("damping", "model"):
        if data.get(key):
            parts.append(f"[{key}]\n" + kv(data[key]))
    return "\n".join(parts)


def save_case(rotor: Rotor, path) -> None:
    """Write a Rotor as a TOML case file that :func:`load_case` reads back to an equal Rotor."""
    Path(path).write_text(dumps_case(rotor_to_dict(rotor)))
