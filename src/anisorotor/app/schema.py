"""The forms of the case editor, read off the case schema of :mod:`anisorotor.cases.files` (its pydantic models):
one field per key, with its kind (number, whole number, text, choice, true/false), choices, default and
unit (the units of ``docs/case-files.md``). A key the schema gains appears in the forms by itself.
"""

from __future__ import annotations

import typing

from anisorotor.cases.files import (BearingSpec, CaseSpec, ContactSpec, CrackSpec, DampingSpec, DiskSpec, ElementSpec,
                                    MaterialSpec, ModelSpec, PointMassSpec, SectionSpec)

#: units of the case keys (docs/case-files.md)
UNITS = {
    "gravity": "m/s^2", "young_modulus": "Pa", "density": "kg/m^3", "shear_modulus": "Pa",
    "width": "m", "thickness": "m", "diameter": "m", "anisotropy": "mu_W", "i_eta": "m^4", "i_zeta": "m^4",
    "i_eta_zeta": "m^4", "area": "m^2", "length": "m", "orientation_deg": "deg", "orientation": "rad",
    "mass": "kg", "polar_inertia": "kg m^2", "axial_inertia": "kg m^2", "inertia_ratio": "Theta_p/Theta_a",
    "eccentricity": "m", "eccentricity_angle_deg": "deg", "eccentricity_angle": "rad", "clearance": "m",
    "stiffness_z": "N/m", "stiffness_y": "N/m", "damping_z": "N s/m", "damping_y": "N s/m",
    "stiffness_zy": "N/m", "stiffness_yz": "N/m", "damping_zy": "N s/m", "damping_yz": "N s/m", "speeds": "rad/s",
    "pedestal_mass": "kg", "support_stiffness_z": "N/m", "support_stiffness_y": "N/m",
    "support_damping_z": "N s/m", "support_damping_y": "N s/m", "axial_inertia_z": "kg m^2",
    "axial_inertia_y": "kg m^2", "principal_angle_deg": "deg", "principal_angle": "rad",
    "angle_deg": "deg", "angle": "rad", "tension_deg": "deg", "tension": "rad",
    "internal_alpha_m": "1/s", "internal_alpha_c": "s", "external_coefficient": "N s/m",
    "stiffness": "N/m", "damping": "N s/m", "friction": "mu", "radius": "m", "slip_velocity": "m/s",
}

#: the tables of a case and their models; ``many``: a list of items, ``named``: a table of named items
TABLES = {
    "": (CaseSpec, "one"), "material": (MaterialSpec, "one"), "sections": (SectionSpec, "named"),
    "elements": (ElementSpec, "many"), "disks": (DiskSpec, "many"), "bearings": (BearingSpec, "many"),
    "point_masses": (PointMassSpec, "many"), "cracks": (CrackSpec, "many"), "contacts": (ContactSpec, "many"),
    "damping": (DampingSpec, "one"),
    "model": (ModelSpec, "one"),
}


def _kind(annotation) -> tuple[str, list]:
    if typing.get_origin(annotation) is dict:
        return "other", []
    args = [a for a in typing.get_args(annotation) if a is not type(None)]
    if all(typing.get_origin(a) is list for a in (args or [annotation])):
        return "numbers", []  # a list of numbers (a bearing's speeds)
    if typing.get_origin(annotation) is typing.Literal:
        return "choice", list(typing.get_args(annotation))
    if args and typing.get_origin(args[0]) is typing.Literal:
        return "choice", list(typing.get_args(args[0]))
    base = args[0] if args else annotation
    return {float: "number", int: "integer", bool: "bool", str: "text"}.get(base, "other"), []


def fields(model) -> list[dict]:
    """The form fields of one table: numbers (or a list of them, written "a, b, c", where the key takes
    one: a coefficient tabulated over speed), whole numbers, text, choices, true/false; a nested table
    (a disk's blades) is a field of kind "other", edited as JSON.
    """
    out = []
    for name, info in model.model_fields.items():
        kind, options = _kind(info.annotation)
        if kind == "other" and typing.get_origin(info.annotation) is dict:
            continue  # the case's own tables (sections, ...) are forms of their own
        default = None if info.is_required() else info.default
        out.append({"name": name, "kind": kind, "options": options, "required": info.is_required(),
                    "default": default if isinstance(default, (int, float, str, bool)) else None,
                    "unit": UNITS.get(name, "")})
    return out


def schema() -> dict:
    """Every table's fields and shape (one, named or many), for the page."""
    # the case's top level lists its own scalars only: its tables (sections, elements, ...) have forms of their own
    return {table: {"fields": [f for f in fields(model) if table or f["name"] not in TABLES], "shape": shape}
            for table, (model, shape) in TABLES.items()}
