"""Rotors saved by ROSS (``Rotor.save``) brought in as anisorotor cases, without ROSS installed.

A ROSS rotor file is TOML: one table per element, keyed ``"ClassName_tag"``, holding the
element's arguments (shaft elements: their geometry and material) and, for bearings and seals,
their coefficient tables as stored.  :func:`ross_to_case` turns that into an anisorotor case
dictionary (validated before anything is written), :func:`import_ross` writes it as a case file
and :func:`from_ross` takes a live ROSS rotor (where ROSS is installed: it is saved by ROSS's own
``Rotor.save`` and read back here).  ROSS 2.3 (Python 3.11) and ROSS 3.1 files are read.

Axis mapping (docs/ross.md).  ROSS has its shaft along z, x horizontal, y vertical (up), and its
rotor spins positively from x towards y.  anisorotor has its shaft along x, gravity along +z and the
rotor turning positively from z towards y.  A ROSS displacement ``(x, y)`` is the anisorotor
``(z, y) = (-y_R, x_R)``: vertical stays vertical, and a positive (forward) whirl in ROSS is a
positive (forward) whirl here.  With ``P = [[0, 1], [-1, 0]]`` (``q_R = P q``) every 2 x 2
coefficient matrix maps as ``K = P^T K_R P``:

``k_z = k_yy``, ``k_y = k_xx``, ``k_zy = -k_yx``, ``k_yz = -k_xy`` (and the same for damping),

so a ROSS cross-coupling ``k_xy = q, k_yx = -q`` (destabilising the forward whirl) becomes
``k_zy = q, k_yz = -q``, which destabilises the forward whirl here too.  Nodes keep their
numbers; axial and torsional coefficients (``kzz``, ``czz``, ``mzz``) are ignored, as anisorotor
models lateral motion only.  A bearing linked (``n_link``) to a support node with a point mass and a
support bearing to the ground is a bearing with a pedestal (``pedestal_mass``, ``support_*``).

Speed-dependent coefficients are evaluated as ROSS evaluates them at a running speed (synchronous,
whirl frequency = speed): ROSS 2.3 fits ``scipy.interpolate.UnivariateSpline`` to four or more
points (linear / quadratic ``interp1d`` for two / three), ROSS 3.1 interpolates by PCHIP (or
linearly, its ``interpolation`` key) with linear extrapolation from the end slopes, and a 2-D
(speed x frequency) table on its diagonal.  anisorotor's tables are linear in speed, so where ROSS's
rule is not linear the table is resampled from ROSS's own interpolant: points are added by bisection
until the linear table is within ``rtol`` of ROSS's curve (:func:`refined_grid`), or ``resample`` points
in every interval.  Or ``speed=W`` freezes every coefficient at W.
"""

from __future__ import annotations

import math
import os
import re
import tempfile
import tomllib
import warnings
from pathlib import Path

import numpy as np

from anisorotor.cases.files import CaseError, build_rotor, dumps_case, validate
from anisorotor.model.speed_table import SpeedTableError

__all__ = ["read_ross", "ross_to_case", "import_ross", "from_ross", "ross_coefficient", "ROSS_TO_ANISOROTOR",
           "refined_grid", "RTOL"]

#: anisorotor bearing key -> (ROSS coefficient, sign): K = P^T K_R P with q_R = P q, P = [[0, 1], [-1, 0]]
ROSS_TO_ANISOROTOR = {
    "z": ("yy", 1.0), "y": ("xx", 1.0), "zy": ("yx", -1.0), "yz": ("xy", -1.0),
}

_SHAFT_KEYS = ("L", "idl", "odl", "material", "n")
_IGNORED_KEYS = {"tag", "color", "scale_factor"}


class _RossError(CaseError):
    """A ROSS file that cannot be imported (one line: file, element, key, reason)."""


# ----------------------------------------------------------------- reading
def read_ross(path) -> tuple[str, dict]:
    """``(label, data)`` of a ROSS rotor file: its TOML tables, checked to be a ROSS rotor."""
    p = Path(path)
    label = str(p)
    if not p.is_file():
        raise _RossError(f"{label}: no such file" if not p.exists() else f"{label}: not a file")
    try:
        data = tomllib.loads(p.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise _RossError(f"{label}: not a ROSS rotor file (invalid TOML: {exc})") from None
    if "ross_version" not in data:
        raise _RossError(f"{label}: ross_version: missing: not a file written by ROSS's Rotor.save")
    if not any(_class_of(k) == "ShaftElement" for k in data):
        raise _RossError(f"{label}: no ShaftElement: a ROSS rotor file has shaft elements")
    return label, data


def _class_of(key: str) -> str:
    return key.split("_")[0]


def _version(data: dict) -> int:
    """The ROSS major version that wrote the file (2 or 3)."""
    text = str(data.get("ross_version", ""))
    m = re.match(r"(\d+)\.", text)
    if not m or int(m.group(1)) not in (2, 3):
        raise ValueError(f"ross_version: files of ROSS 2.x and 3.x are read, got {text!r}")
    return int(m.group(1))


def _get(el: dict, key: str, where: str):
    if key not in el:
        raise ValueError(f"{where}.{key}: missing")
    return el[key]


def _number(el: dict, key: str, where: str, default=None) -> float:
    v = el.get(key, default) if default is not None else _get(el, key, where)
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"{where}.{key}: expected a number, got {v!r}")
    x = float(v)
    if not math.isfinite(x):
        raise ValueError(f"{where}.{key}: must be finite, got {v!r}")
    return x


def _node(el: dict, key: str, where: str) -> int:
    """A node number: an integer, not negative."""
    v = _get(el, key, where)
    if isinstance(v, bool) or not isinstance(v, int) or v < 0:
        raise ValueError(f"{where}.{key}: expected a node number (an integer, 0 or more), got {v!r}")
    return v


def _flag(el: dict, key: str, where: str) -> bool:
    """A shaft element's option (true where the file leaves it out, as ROSS's default)."""
    v = el.get(key, True)
    if not isinstance(v, bool):
        raise ValueError(f"{where}.{key}: expected true or false, got {v!r}")
    return v


def _numbers(raw) -> bool:
    """Whether ``raw`` is a number or a (nested) list of numbers (TOML's, not bools)."""
    if isinstance(raw, list):
        return all(_numbers(r) for r in raw)
    return isinstance(raw, (int, float)) and not isinstance(raw, bool)


def _array(raw, where: str) -> np.ndarray:
    """A coefficient or axis of a bearing table as an array: numbers in rows of one length, finite, not empty."""
    if not _numbers(raw):
        raise ValueError(f"{where}: expected a number or a table of numbers, got {raw!r}")
    try:
        values = np.asarray(raw, dtype=float)
    except ValueError:
        raise ValueError(f"{where}: a table's rows must have one length, got {raw!r}") from None
    if values.size == 0:
        raise ValueError(f"{where}: an empty table")
    if not np.all(np.isfinite(values)):
        raise ValueError(f"{where}: must be finite, got {raw!r}")
    return values


# -------------------------------------------------------- ROSS's interpolation
def _axis_interpolant(axis, values, rule: str):
    """ROSS's interpolant of ``values`` along ``axis`` (first axis of ``values``), as a function of x."""
    from scipy import interpolate

    axis = np.asarray(axis, dtype=float)
    values = np.asarray(values, dtype=float)
    if axis.size == 1:
        return lambda x: np.broadcast_to(values[0], np.shape(x) + values.shape[1:]).copy()
    if rule == "ross2":  # ROSS 2.3 BearingElement._process_coefficient
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                return interpolate.UnivariateSpline(axis, values)
        except Exception:  # noqa: BLE001 - ROSS catches everything here, then tries interp1d
            if axis.size not in (2, 3):
                raise ValueError("coefficients and frequency must have the same dimension") from None
            return interpolate.interp1d(axis, values, kind=axis.size - 1, fill_value="extrapolate")
    if axis.size == 2 or rule == "linear":  # ROSS 3.1 _AxisInterpolator
        return interpolate.interp1d(axis, values, axis=0, kind="linear", fill_value="extrapolate")
    pchip = interpolate.PchipInterpolator(axis, values, axis=0, extrapolate=True)
    d = pchip.derivative()
    lo, hi = axis[0], axis[-1]

    def linear_ends(x):
        x = np.asarray(x, dtype=float)
        c = np.clip(x, lo, hi)
        off = (x - c).reshape(x.shape + (1,) * (values.ndim - 1))
        below = (x < lo).reshape(off.shape)
        return pchip(c) + off * np.where(below, d(lo), d(hi))

    return linear_ends


def ross_coefficient(el: dict, name: str, version: int, where: str):
    """``(f, axis, linear)``: ROSS's synchronous value ``f(speed)`` of coefficient ``name`` of a
    bearing table ``el``, its tabulation points and whether ROSS's rule is linear between them.
    """
    values = _array(el.get(name, 0.0), f"{where}.{name}")
    if version == 2:  # BearingElement's 'frequency'; a CylindricalBearing saves its table over 'speed', which
        # ROSS 2.3 passes on as the frequency when it reads the file back
        key = "frequency" if "frequency" in el else "speed"
        rule = "ross2"
        axes = [np.atleast_1d(_array(el[key], f"{where}.{key}"))] if key in el and values.size > 1 else []
    else:
        rule = el.get("interpolation", "pchip")
        if rule not in ("pchip", "linear"):
            raise ValueError(f"{where}.interpolation: 'pchip' or 'linear', got {rule!r}")
        axes = [np.atleast_1d(_array(el[k], f"{where}.{k}")) for k in ("speed", "frequency")
                if k in el] if values.size > 1 else []
    names = [key] if version == 2 else [k for k in ("speed", "frequency") if k in el]
    for a, k in zip(axes, names):
        if a.ndim != 1 or np.any(np.diff(a) <= 0):
            raise ValueError(f"{where}.{k}: the table's axis must be a list of ascending numbers, got {a.tolist()}")
    values = values.reshape(-1) if values.ndim <= 1 else values
    if not axes and values.size > 1 and not np.all(values == values.flat[0]):
        raise ValueError(f"{where}.{name}: a table of {values.size} values without its speed or frequency axis")
    if not axes or values.size == 1 or np.all(values == values.flat[0]):
        c = float(values.flat[0])
        return (lambda s: _like(s, np.full(np.shape(s), c))), np.array([]), True
    if values.shape != tuple(a.size for a in axes):
        raise ValueError(f"{where}.{name}: a table of shape {values.shape} on axes of "
                         f"{tuple(a.size for a in axes)} points")
    first = _axis_interpolant(axes[0], values, rule)
    if len(axes) == 1:
        linear = rule == "linear" or axes[0].size == 2
        return (lambda s: _like(s, first(s))), axes[0], linear

    def diagonal(s):  # 3.1: along speed first, then along frequency, at frequency = speed
        x = np.atleast_1d(np.asarray(s, dtype=float))
        out = np.empty(x.size)
        for i in range(0, x.size, 256):  # the frequency interpolant of each row, all rows at once, in blocks
            xs = x[i:i + 256]
            along = _axis_interpolant(axes[1], np.asarray(first(xs)).T, rule)(xs)
            out[i:i + xs.size] = np.diagonal(along)
        return _like(s, out.reshape(np.shape(s)))

    return diagonal, np.union1d(axes[0], axes[1]), False


def _like(s, value):
    """``value`` as a float where the speed ``s`` is a number, as an array of its shape where it is an array."""
    return float(value) if np.ndim(s) == 0 else np.asarray(value, dtype=float)


# ------------------------------------------------------------------ elements
def _material_key(mat: dict, where: str) -> tuple:
    return tuple(_number(mat, k, f"{where}.material") for k in ("E", "rho", "G_s"))


def _hutchinson(idl, odl, idr, odr, nu) -> float:
    """ROSS's 'hutchinson' shear coefficient of a hollow circle (Hutchinson 2001), mean diameters."""
    r2 = ((idl + idr) / 2 / ((odl + odr) / 2)) ** 2
    r12 = (1 + r2) ** 2
    return 6 * r12 * (1 + nu) / (r12 * (7 + 12 * nu + 4 * nu * nu) + 4 * r2 * (5 + 6 * nu + 2 * nu * nu))


def _shaft(shafts: list[tuple[str, dict]]):
    """Sections, materials, elements and layers of the shaft elements.

    ROSS numbers its shaft elements ``n = 0, 1, ...`` along the shaft; several elements with one ``n``
    (a sleeve or an impeller hub over the shaft) share its nodes and are added in parallel: the innermost
    (smallest ``idl``) is the case's element, the others its layers (``[[layers]]``).
    """
    by_n: dict = {}
    for key, el in shafts:
        by_n.setdefault(_node(el, "n", f"[{key}]"), []).append((key, el))
    ns = sorted(by_n)
    if ns != list(range(len(by_n))):
        raise ValueError(f"ShaftElement.n: shaft elements must be numbered 0..{len(by_n) - 1} along the "
                         f"shaft (got {ns})")
    ordered, positions = [], []
    for n in ns:
        group = sorted(by_n[n], key=lambda kv: _number(kv[1], "idl", f"[{kv[0]}]"))
        lengths = [_number(el, "L", f"[{key}]") for key, el in group]
        for (key, _), length in zip(group[1:], lengths[1:]):
            if abs(length - lengths[0]) > 1e-9 * lengths[0]:
                raise ValueError(f"[{key}].L: the layered elements at n = {n} have one length, got {length} and "
                                 f"{lengths[0]} ([{group[0][0]}])")
        ordered += group
        positions += [None] + [n] * (len(group) - 1)
    sections: dict[str, dict] = {}
    materials: dict[tuple, tuple[str, dict]] = {}
    elements: list[dict] = []
    layers: list[dict] = []
    for (key, el), layer_of in zip(ordered, positions):
        where = f"[{key}]"
        for k in _SHAFT_KEYS:
            _get(el, k, where)
        for k in ("axial_force", "torque", "alpha", "beta"):
            if _number(el, k, where, 0.0) != 0.0:
                raise ValueError(f"{where}.{k}: {k.replace('_', ' ')} is not modelled by anisorotor "
                                 f"(only 0 can be imported)")
        gyro, rotary = _flag(el, "gyroscopic", where), _flag(el, "rotary_inertia", where)
        if not gyro and rotary:
            raise ValueError(f"{where}.gyroscopic: anisorotor drops the gyroscopic moments only together with the "
                             f"rotary inertia (rotary_inertia = false)")
        mat = el["material"]
        if not isinstance(mat, dict):
            raise ValueError(f"{where}.material: expected the material table (name, rho, E, G_s)")
        e, rho, g = _material_key(mat, where)
        mkey = (e, rho, g)
        if mkey not in materials:
            base = re.sub(r"[^A-Za-z0-9_-]", "_", str(mat.get("name", "material"))) or "material"
            name = base if base not in {n for n, _ in materials.values()} else f"{base}_{len(materials)}"
            materials[mkey] = (name, {"young_modulus": e, "density": rho, "shear_modulus": g})
        geometry = [_number(el, k, where, el.get(k.replace("r", "l")) if k.endswith("r") else None)
                    for k in ("idl", "odl", "idr", "odr")]
        idl, odl, idr, odr = geometry
        shear = _flag(el, "shear_effects", where)
        kappa = None
        if shear and el.get("shear_method_calc", "cowper") == "hutchinson":
            kappa = _hutchinson(idl, odl, idr, odr, e / (2 * g) - 1)
        elif shear and el.get("shear_method_calc", "cowper") != "cowper":
            raise ValueError(f"{where}.shear_method_calc: 'cowper' or 'hutchinson', got {el['shear_method_calc']!r}")

        def section(od, id_, kappa=kappa):
            spec = {"shape": "annulus", "diameter": od, "inner_diameter": id_}
            if kappa is not None:
                spec["shear_coefficient"] = kappa
            for name, s in sections.items():
                if s == spec:
                    return name
            name = f"section{len(sections)}"
            sections[name] = spec
            return name

        head = {"length": _number(el, "L", where)} if layer_of is None else {"element": layer_of}
        item = {**head, "section": section(odl, idl), "_material": mkey,
                "_shear": shear, "_rotary": rotary, "_gyro": gyro}
        if (idr, odr) != (idl, odl):
            item["section_right"] = section(odr, idr)
        (elements if layer_of is None else layers).append(item)
    return sections, materials, elements, layers


def _options(elements: list[dict], materials: dict) -> tuple[dict, dict, dict]:
    """The [model], [material] / [materials] and per-element keys of the shaft (its elements and layers)."""
    model: dict = {"shaft": "distributed"}
    for flag, key in (("_shear", "shear"), ("_rotary", "rotary_inertia")):
        values = [el[flag] for el in elements]
        common = max(set(values), key=values.count)
        model[key] = common
        for el in elements:
            if el[flag] != common:
                el[key] = el[flag]
    names = {k: n for k, (n, _) in materials.items()}
    first = next(iter(materials.values()))[1]
    extra = {"materials": {n: m for n, m in materials.values()}} if len(materials) > 1 else {}
    for el in elements:
        if not el["_rotary"] and el.pop("_gyro"):  # ROSS keeps the gyroscopic moments without rotary inertia
            el["gyroscopic"] = True
        el.pop("_gyro", None)
        mkey = el.pop("_material")
        el.pop("_shear"), el.pop("_rotary")
        if extra:
            el["material"] = names[mkey]
    return model, first, extra


def _bearing_tables(items: list[tuple[str, dict]], version: int, speed, resample: int | None, rtol: float) -> dict:
    """One anisorotor bearing (dict) for the bearing-like ROSS elements at one node, summed."""
    node = _node(items[0][1], "n", f"[{items[0][0]}]")
    funcs: dict[str, list] = {}
    grid: np.ndarray = np.array([])
    linear = True
    for key, el in items:
        where = f"[{key}]"
        for part in ("k", "c", "m"):
            for ij in ("xx", "yy", "xy", "yx"):
                name = part + ij
                if name == "kyy" and "kyy" not in el:
                    name = "kxx"
                if name == "cyy" and "cyy" not in el:
                    name = "cxx"
                if name == "myy" and "myy" not in el:
                    name = "mxx"
                f, axis, lin = ross_coefficient(el, name, version, where)
                funcs.setdefault(part + ij, []).append(f)
                grid = np.union1d(grid, axis)
                linear = linear and lin
    def curve(name):
        return lambda s: sum(f(s) for f in funcs[name])

    if speed is not None:
        if grid.size > 1 and not grid[0] <= speed <= grid[-1]:  # ROSS itself would extrapolate from the ends
            raise SpeedTableError(f"speed: {speed:g} rad/s is outside the coefficient table of [{items[0][0]}] at node "
                             f"{node} ({grid[0]:g} to {grid[-1]:g} rad/s); coefficients are not extrapolated")
        grid = np.array([float(speed)])
    elif grid.size > 1 and not linear and resample is not None:
        fine = [np.linspace(a, b, resample + 2)[:-1] for a, b in zip(grid[:-1], grid[1:])]
        grid = np.union1d(np.concatenate(fine), grid)
    elif grid.size > 1 and not linear:
        grid = refined_grid([[curve(part + ij) for ij in ("xx", "yy", "xy", "yx")] for part in "kcm"], grid, rtol,
                            f"[{items[0][0]}]")
    if grid.size == 0:
        grid = np.array([0.0])

    def table(name):
        return np.asarray(curve(name)(grid), dtype=float)

    out: dict = {"node": node, "kind": "flexible"}
    variable = False
    for part, ours in (("k", "stiffness"), ("c", "damping")):
        for suffix, (ross, sign) in ROSS_TO_ANISOROTOR.items():
            vals = sign * table(part + ross) + 0.0
            if np.all(vals == vals[0]):
                if vals[0] != 0.0 or len(suffix) == 1:
                    out[f"{ours}_{suffix}"] = float(vals[0])
            else:
                out[f"{ours}_{suffix}"] = vals.tolist()
                variable = True
    if variable:
        out["speeds"] = grid.tolist()
    m = {ij: table("m" + ij) for ij in ("xx", "yy", "xy", "yx")}
    if np.any(m["xy"]) or np.any(m["yx"]) or np.any(m["xx"] != m["yy"]) or np.any(m["xx"] != m["xx"][0]):
        raise ValueError(f"[{items[0][0]}].mxx: bearing mass must be isotropic and constant "
                         f"(mxx = myy, mxy = myx = 0) to be imported")
    if m["xx"][0]:
        out["mass"] = float(m["xx"][0])
    return out


#: the default resampling tolerance (:func:`refined_grid`)
RTOL = 1e-6
#: the most points a resampled coefficient table may have (a bearing's, all its coefficients on one grid)
MAX_TABLE_POINTS = 20000
#: where the linear interpolant's error is measured in every interval (fractions of its width)
_PROBES = (0.25, 0.5, 0.75)


def refined_grid(groups, knots, rtol: float, where: str = "table") -> np.ndarray:
    """``knots`` with points added by bisection until, in every interval, linear interpolation between its
    ends is within ``rtol`` of each curve of ``groups`` (lists of functions of speed, on arrays: ROSS's
    interpolants) at the interval's quarter points, relative to the largest magnitude of its group at the
    knots (a bearing's stiffness coefficients are one group, its damping coefficients another: an error in
    a cross-coupling counts against the bearing's stiffness, as it acts beside it).

    ROSS's interpolants are cubic (or, on a 2-D table's diagonal, of degree six) between the table points,
    all of which are knots here, so the error of the linear interpolant falls as the square of the interval
    and the probes measure it.  More than :data:`MAX_TABLE_POINTS` points is an error naming ``where``.
    """
    knots = np.asarray(knots, dtype=float)
    curves, scales = [], []
    for group in groups:
        scale = max(float(np.max(np.abs(c(knots)))) for c in group) or 1.0
        curves += list(group)
        scales += [scale] * len(group)
    probes = np.asarray(_PROBES)[:, None]
    lo, hi = knots[:-1], knots[1:]
    accepted = [knots]
    count = knots.size
    while lo.size:
        x = np.concatenate([lo, hi, (lo + probes * (hi - lo)).ravel()])
        worst = np.zeros(lo.size)
        for c, scale in zip(curves, scales):
            y = c(x).reshape(-1, lo.size)
            line = y[0] + probes * (y[1] - y[0])
            worst = np.maximum(worst, np.max(np.abs(y[2:] - line), axis=0) / scale)
        bad = worst > rtol
        count += int(bad.sum())
        if count > MAX_TABLE_POINTS:
            raise ValueError(f"{where}: resampling ROSS's coefficient curves to rtol {rtol:g} needs more than "
                             f"{MAX_TABLE_POINTS} speeds; give a larger rtol, resample or speed")
        mid = 0.5 * (lo[bad] + hi[bad])
        accepted.append(mid)
        lo, hi = np.concatenate([lo[bad], mid]), np.concatenate([mid, hi[bad]])
    return np.unique(np.concatenate(accepted))


def _pedestal(items: list[tuple[str, dict]], mass: float, version: int) -> dict:
    """The pedestal keys of a bearing whose ``n_link`` is a support node: the point mass there and the
    supports from it to the ground (constant, direct: anisorotor's pedestal), mapped like every bearing.
    """
    out = {"pedestal_mass": mass, "support_stiffness_z": 0.0, "support_stiffness_y": 0.0,
           "support_damping_z": 0.0, "support_damping_y": 0.0}
    for key, el in items:
        where = f"[{key}]"
        if el.get("n_link") is not None:
            raise ValueError(f"{where}.n_link: a chain of supports (a support on a support) is not imported")
        for part, ours in (("k", "support_stiffness"), ("c", "support_damping")):
            for ij in ("xx", "yy", "xy", "yx", "m"):
                name = part + ij if ij != "m" else "m" + ("xx" if part == "k" else "yy")
                f, axis, _ = ross_coefficient(el, name if name in el or ij in ("xy", "yx", "m") else part + "xx",
                                              version, where)
                if axis.size:
                    raise ValueError(f"{where}.{name}: a pedestal's support to the ground must be constant")
                value = f(0.0)
                if ij in ("xy", "yx", "m"):
                    if value:
                        raise ValueError(f"{where}.{name}: a pedestal's support is direct and massless "
                                         f"(cross-coupled or massive supports are not imported)")
                    continue
                out[f"{ours}_{'z' if ij == 'yy' else 'y'}"] += value  # (z, y) = (-y_R, x_R)
    return out


def ross_to_case(data: dict, label: str = "ROSS file", speed: float | None = None, resample: int | None = None,
                 rtol: float = RTOL) -> dict:
    """The anisorotor case dictionary of a ROSS rotor file's ``data`` (see the module notes).

    Parameters
    ----------
    data : dict
        The TOML tables of the file (:func:`read_ross`).
    label : str
        Names the file in error messages and in the case's description.
    speed : float or None
        Freeze every bearing coefficient at this speed (rad/s), as ROSS evaluates it there;
        None: keep the speed tables.
    resample : int or None
        Points added in every interval of a table whose ROSS interpolation is not linear;
        None: as many as ``rtol`` needs (:func:`refined_grid`).
    rtol : float
        With ``resample`` None: the largest error of the written (linear) table against ROSS's curves at
        the probe points, relative to the bearing's largest stiffness (for its stiffness coefficients) or
        damping (for its damping coefficients) over the table.

    Raises
    ------
    CaseError
        One line naming the file, the element and key, and the reason.
    """
    if resample is not None and resample < 0:
        raise CaseError(f"{label}: resample: must not be negative, got {resample}")
    if not (math.isfinite(rtol) and 0 < rtol < 1):
        raise CaseError(f"{label}: rtol: must be between 0 and 1, got {rtol}")
    try:
        return _to_case(data, label, speed, resample, rtol)
    except (CaseError, SpeedTableError):  # a speed outside a table is the argument's fault, not the file's
        raise
    except (ValueError, TypeError, KeyError) as exc:
        raise _RossError(f"{label}: {exc}") from None


def _groups(data: dict) -> dict[str, list]:
    """The file's element tables ``(key, table)`` by kind: shaft, disk, bearing (bearings and seals), mass."""
    groups: dict[str, list] = {"shaft": [], "disk": [], "bearing": [], "mass": []}
    for key, el in data.items():
        if key in ("ross_version", "parameters") or key.startswith("_"):
            continue
        if not isinstance(el, dict):
            raise ValueError(f"{key}: expected an element table")
        cls = _class_of(key)
        if cls == "ShaftElement":
            groups["shaft"].append((key, el))
        elif cls == "DiskElement":
            groups["disk"].append((key, el))
        elif cls == "PointMass":
            groups["mass"].append((key, el))
        elif "kxx" in el:  # BearingElement, SealElement and their kinds: coefficient tables
            groups["bearing"].append((key, el))
        elif "Bearing" in cls or "Seal" in cls:  # one that ROSS's save left without its coefficients
            raise ValueError(f"[{key}].kxx: missing: a ROSS {cls} is saved with its coefficient tables (kxx, ...)")
        else:
            raise ValueError(f"[{key}]: a ROSS {cls} cannot be imported (shaft elements, disks, bearings, "
                             f"seals and point masses can)")
    if not groups["bearing"]:
        raise ValueError("no BearingElement: a ROSS rotor file has its bearings (or seals) after the shaft and disks; "
                         "a file whose save stopped early ends before them")
    return groups


def _to_case(data: dict, label: str, speed, resample: int | None, rtol: float) -> dict:
    version = _version(data)
    params = data.get("parameters", {}) or {}
    if not isinstance(params, dict):
        raise ValueError(f"parameters: expected the rotor's parameters table, got {params!r}")
    for k in ("alpha", "beta", "default_damping_ratio"):
        if _number(params, k, "parameters", 0.0) != 0.0:
            raise ValueError(f"parameters.{k}: ROSS's proportional damping is not modelled by anisorotor")
    groups = _groups(data)
    sections, materials, elements, layers = _shaft(groups["shaft"])
    model, material, extra = _options(elements + layers, materials)
    n_nodes = len(elements) + 1
    disks: dict[int, dict] = {}
    for key, el in groups["disk"]:
        where = f"[{key}]"
        node = _node(el, "n", where)
        d = disks.setdefault(node, {"node": node, "mass": 0.0, "polar_inertia": 0.0, "axial_inertia": 0.0})
        d["mass"] += _number(el, "m", where)
        d["polar_inertia"] += _number(el, "Ip", where)
        d["axial_inertia"] += _number(el, "Id", where)
    by_node: dict[int, list] = {}
    for key, el in groups["bearing"]:
        by_node.setdefault(_node(el, "n", f"[{key}]"), []).append((key, el))
    point_masses: list[dict] = []
    pedestal_mass: dict[int, float] = {}
    for key, el in groups["mass"]:
        where = f"[{key}]"
        node = _node(el, "n", where)
        mx, my = _number(el, "mx", where, el.get("m")), _number(el, "my", where, el.get("m"))
        if mx != my:
            raise ValueError(f"{where}.mx: an anisotropic point mass (mx != my) cannot be imported")
        if 0 <= node < n_nodes:
            point_masses.append({"node": node, "mass": mx})
        else:  # on a support node: a pedestal's mass
            pedestal_mass[node] = pedestal_mass.get(node, 0.0) + mx
    bearings, linked = [], set()
    for n in sorted(k for k in by_node if k < n_nodes):
        links = {_node(el, "n_link", f"[{key}]") if el.get("n_link") is not None else None
                 for key, el in by_node[n]}
        if len(links) > 1:
            raise ValueError(f"[{by_node[n][0][0]}].n_link: the bearings at node {n} link to different nodes")
        bearing = _bearing_tables(by_node[n], version, speed, resample, rtol)
        link = links.pop()
        if link is not None:
            link = int(link)
            if link < n_nodes or link in linked:
                raise ValueError(f"[{by_node[n][0][0]}].n_link: a support node off the shaft, one per bearing, "
                                 f"is imported (got node {link})")
            if link not in by_node and link not in pedestal_mass:
                raise ValueError(f"[{by_node[n][0][0]}].n_link: node {link} has neither a support bearing nor a "
                                 f"point mass")
            linked.add(link)
            bearing.update(_pedestal(by_node.get(link, []), pedestal_mass.get(link, 0.0), version))
        bearings.append(bearing)
    for n in sorted(set(by_node) | set(pedestal_mass)):
        if n >= n_nodes and n not in linked:
            raise ValueError(f"n: node {n} is off the shaft (nodes 0..{n_nodes - 1}) and no bearing links to it "
                             f"(n_link)")
    case: dict = {"name": Path(label).stem,
                  "description": f"imported from ROSS {data['ross_version']} ({Path(label).name})",
                  "reference": "ROSS Rotor.save file; anisorotor import-ross", "material": material, **extra,
                  "sections": sections, "elements": elements, "disks": list(disks.values()), "bearings": bearings,
                  "model": model}
    if layers:
        case["layers"] = layers
    if point_masses:
        case["point_masses"] = point_masses
    return case


def _file_mode(target: Path) -> int:
    """The mode of the file ``target`` replaces, or of a new file under the process's umask."""
    try:
        return target.stat().st_mode & 0o777
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


# --------------------------------------------------------------- public API
def import_ross(path, out=None, speed: float | None = None, resample: int | None = None,
                rtol: float = RTOL) -> dict:
    """Read a ROSS rotor file and, with ``out``, write it as an anisorotor case file.

    The case is validated (and its rotor built) before anything is written; the file is
    written whole or not at all.  Returns the case dictionary.
    """
    label, data = read_ross(path)
    case = ross_to_case(data, label, speed=speed, resample=resample, rtol=rtol)
    build_rotor(validate(case, label), label)
    if out is not None:
        text = dumps_case(case)
        target = Path(out)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent or ".")
        try:
            with os.fdopen(fd, "w") as fh:
                fh.write(text)
            os.chmod(tmp, _file_mode(target))  # mkstemp's 0600, not the mode a file written here would have
            os.replace(tmp, target)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    return case


def from_ross(rotor, speed: float | None = None, resample: int | None = None, rtol: float = RTOL):
    """The anisorotor :class:`~anisorotor.model.rotor.Rotor` of a live ROSS rotor (needs ROSS installed).

    The rotor is written by ROSS's own ``Rotor.save`` to a temporary file and read back by
    :func:`ross_to_case`, so a live rotor and its saved file import alike.
    """
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "rotor.toml"
        rotor.save(path)
        label, data = read_ross(path)
        case = ross_to_case(data, "ROSS rotor", speed=speed, resample=resample, rtol=rtol)
    return build_rotor(validate(case, "ROSS rotor"), "ROSS rotor")
