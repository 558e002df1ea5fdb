"""The case on screen: opened from the built-in cases, uploaded as TOML, or started empty; checked by the
case schema of :mod:`anisorotor.cases.files` (the command line's), drawn, and written back as TOML.

The page keeps the case as the raw dictionary that a TOML file parses to (what ``--set`` edits on the
command line); every check and every analysis builds the rotor from it with
:func:`anisorotor.cases.files.validate` and :func:`anisorotor.cases.files.build_rotor`, the two steps of
:func:`anisorotor.cases.files.load_case`, so that the numbers are the command line's.
"""

from __future__ import annotations

import base64
import math
from typing import Any

import numpy as np

from anisorotor.cases.files import (SECTION_KEYS, CaseError, SectionSpec, build_rotor, builtin_text, dumps_case,
                                    list_cases, loads_raw, validate)
from anisorotor.analysis.modal import rest_frequency_summary
from anisorotor.app.render import figure_bytes
from anisorotor.app.schema import TABLES, fields
from anisorotor.plotting.modal import plot_rotor

#: the largest TOML upload, bytes (the built-in cases are 1 to 3 kB)
MAX_UPLOAD_BYTES = 256 * 1024
#: the label of a case in error messages, as a file name is on the command line
LABEL = "case"

#: a case to start from: the tables exist, and the schema says what is missing
EMPTY_CASE: dict = {"name": "", "material": {"young_modulus": 210e9}, "sections": {}, "elements": [],
                    "bearings": []}


def builtin(name: str) -> dict:
    """The raw dictionary of the built-in case ``name``: only names that :func:`list_cases` lists are
    read (a name is never a path).
    """
    return loads_raw(builtin_text(str(name)), str(name))


def parse_upload(text: str) -> dict:
    """The raw dictionary of an uploaded case file: at most :data:`MAX_UPLOAD_BYTES`, parsed as TOML only."""
    size = len(text.encode("utf-8"))
    if size > MAX_UPLOAD_BYTES:
        raise CaseError(f"upload: {size} bytes, more than the {MAX_UPLOAD_BYTES // 1024} kB a case file may have")
    return loads_raw(text, "upload")


def without_nulls(raw):
    """The raw case without JSON nulls (an emptied field): TOML has no null, the schema's default applies."""
    if isinstance(raw, dict):
        return {k: without_nulls(v) for k, v in raw.items() if v is not None}
    if isinstance(raw, list):
        return [without_nulls(v) for v in raw if v is not None]
    return raw


def rotor_of(raw: dict):
    """The Rotor of a raw case, by the command line's schema (raises :class:`CaseError`)."""
    if not isinstance(raw, dict):
        raise CaseError(f"{LABEL}: (top level): expected a table of keys, got {type(raw).__name__}")
    return build_rotor(validate(without_nulls(raw), LABEL), LABEL)


def field_error(exc: Exception) -> dict:
    """``{"key", "message"}`` of a case error ``case: KEY: reason``: the page shows it beside field KEY.

    Examples
    --------
    >>> field_error(CaseError("case: material.young_modulous: unknown key (did you mean 'young_modulus'?)"))
    {'key': 'material.young_modulous', 'message': "unknown key (did you mean 'young_modulus'?)"}
    """
    text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    for label in (LABEL, "upload"):
        text = text.removeprefix(f"{label}: ")
    key, sep, msg = text.partition(": ")
    if sep and " " not in key:
        return {"key": key, "message": msg}
    return {"key": "", "message": text}


#: the sketch's size on the page (at the 120 dpi of figure_bytes)
SKETCH_INCHES = (6.0, 3.6)


def check(raw):
    """What the page shows of a case as it is edited: valid or the first schema error, the rotor sketch
    (PNG, the library's :func:`~anisorotor.plotting.modal.plot_rotor`), each section drawn with mu_W, a summary.
    """
    out = {"ok": False, "error": None, "sections": sections_view(raw), "sketch": None, "summary": None}
    try:
        rotor = rotor_of(raw)
    except (CaseError, ValueError) as exc:
        out["error"] = field_error(exc)
        return out

    out["ok"] = True
    # drawn at about the width it is shown at (half a 1400 px window), so that its labels are >= 11 px there
    png = figure_bytes(lambda: plot_rotor(rotor, figsize=SKETCH_INCHES), "png")
    out["sketch"] = "data:image/png;base64," + base64.b64encode(png).decode()
    wn, note = rest_frequency_summary(rotor)
    out["summary"] = {"name": rotor.name, "total_length": rotor.total_length, "elements": len(rotor.elements),
                      "disks": len(rotor.disks), "bearings": len(rotor.bearings), "nodes": len(rotor.node_positions),
                      "natural_frequencies": wn[:6], **({"note": note} if note else {})}
    return out


def sections_view(raw) -> dict:
    """Each section of the raw case that the schema accepts on its own: mu_W (Eq. 2.142), the principal
    moments and its outline in the (eta*, zeta*) frame (mm); an ``error`` for one it refuses.
    """
    out = {}
    sections = raw.get("sections", {}) if isinstance(raw, dict) else {}
    for name, sec in (sections.items() if isinstance(sections, dict) else []):
        try:
            spec = SectionSpec.model_validate(without_nulls(sec))
            built = spec.build()
            lo, hi = built.principal_moments
            out[name] = {"anisotropy": built.anisotropy, "i_min": lo, "i_max": hi,
                         "outline": outline(spec, built), "equivalent": spec.shape == "general"}
        except (ValueError, TypeError) as exc:
            out[name] = {"error": str(exc).splitlines()[0]}
    return out


def outline(spec, built):
    """Outline of a section in its (eta*, zeta*) frame, mm: width along eta*, thickness along zeta*.
    A general section (moments only) is drawn as the rectangle with its principal moments, turned to
    its principal axes.
    """
    t = np.linspace(0, 2 * np.pi, 73)
    if spec.shape == "rectangle":
        b, h = built.width / 2, built.thickness / 2
        pts = np.array([[-b, -h], [b, -h], [b, h], [-b, h]])
    elif spec.shape == "circle":
        pts = spec.diameter / 2 * np.c_[np.cos(t), np.sin(t)]
    elif spec.shape == "ellipse":
        pts = np.c_[spec.width / 2 * np.cos(t), spec.thickness / 2 * np.sin(t)]
    elif spec.shape == "flatted_circle":
        r = spec.diameter / 2
        pts = np.c_[r * np.cos(t), np.clip(r * np.sin(t), -spec.thickness / 2, spec.thickness / 2)]
    else:
        lo, hi = built.principal_moments
        bh = math.sqrt(12 * math.sqrt(lo * hi))  # b h of the rectangle with b h^3 / 12 = lo, h b^3 / 12 = hi
        b = math.sqrt(bh * math.sqrt(hi / lo))
        h = bh / b
        a = 0.5 * math.atan2(-2 * built.i_eta_zeta_star, built.i_eta_star - built.i_zeta_star)
        box = np.array([[-b, -h], [b, -h], [b, h], [-b, h]]) / 2
        pts = box @ np.array([[math.cos(a), math.sin(a)], [-math.sin(a), math.cos(a)]])
    return (1e3 * pts).round(6).tolist()


def to_toml(raw):
    """The TOML text of a (valid) raw case, in the layout of the docs, every float to its last digit:
    what the command line loads unchanged.
    """
    raw = without_nulls(raw)
    rotor_of(raw)  # a case that does not load is not offered as a file
    return dumps_case(typed(raw))


def typed(raw: dict) -> dict:
    """The raw case with whole numbers in number fields written as floats (JSON, and so the page, writes
    2.1e11 as 210000000000): the TOML file then reads as the case file it came from.

    Examples
    --------
    >>> typed({"gravity": 0, "material": {"young_modulus": 210000000000}, "elements": [{"length": 1}]})
    {'gravity': 0.0, 'material': {'young_modulus': 210000000000.0}, 'elements': [{'length': 1.0}]}
    """

    def fix(obj, model):
        if not isinstance(obj, dict):
            return obj
        numbers = {f["name"] for f in fields(model) if f["kind"] == "number"}
        return {k: float(v) if k in numbers and isinstance(v, int) and not isinstance(v, bool) else v
                for k, v in obj.items()}

    out = fix(raw, TABLES[""][0])
    for table, (model, shape) in TABLES.items():
        if not table or table not in out:
            continue
        value = out[table]
        if shape == "one":
            out[table] = fix(value, model)
        elif shape == "named" and isinstance(value, dict):
            out[table] = {name: fix(v, model) for name, v in value.items()}
        elif shape == "many" and isinstance(value, list):
            out[table] = [fix(v, model) for v in value]
    return out


def section_keys() -> dict:
    """The keys each section shape takes (the schema's own table), for the section forms."""
    out = {}
    table: dict[str, Any] = SECTION_KEYS
    for shape, (need, alternatives) in table.items():
        extra: set[str] = set()
        for alt in alternatives:
            extra |= alt
        keys = sorted(need) + sorted(extra - need) + ["area", "shear_coefficient"]
        if shape == "general":
            keys.insert(2, "i_eta_zeta")
        out[shape] = list(dict.fromkeys(keys))
    return out


def catalogue() -> dict:
    """The built-in cases with their one-line description."""
    return list_cases()


__all__ = ["builtin", "parse_upload", "rotor_of", "field_error", "check", "to_toml", "catalogue", "EMPTY_CASE",
           "MAX_UPLOAD_BYTES", "section_keys"]
