"""Phase parts: how a coefficient matrix varies with the rotation angle ``phi = Omega t``.

A coefficient ``X`` of the equations (``M, D0, D1, K0 .. K3``) is

    X(phi) = X + sum_parts w_part(phi) X_part

with every part kept in the same dict as ``X``, under ``X`` followed by a suffix that names its weight:
* ``c{k}`` / ``s{k}``: ``cos k phi`` / ``sin k phi``.  A part that does not turn with the frame gives
  order 2 (an anisotropic bearing in the rotating frame, an asymmetric shaft in the fixed frame,
  Eqs. 2.104-2.108); a breathing crack gives order 1 in the rotating frame and 1 and 3 in the fixed one.
* ``...|open:{theta}`` (``theta`` in rad, ``repr`` of a float): the same, times the switching gate
  ``H(cos(phi + theta))``, 1 for half a turn and 0 for the other half (Gasch's crack, open while its
  mouth is on the tension side); ``|open:{theta}`` alone is the gate with no trigonometric factor.
* ``...|open:{theta}|crack:{k}``: the gate of crack ``k`` of the rotor (``breathing = "response"``), which
  the time integration opens on the sign of the bending strain at the crack's mouth, computed from the state
  (:func:`anisorotor.equations.assembly.crack_strain_rows`); every other analysis takes its weight-dominated
  limit, the phase gate ``H(cos(phi + theta))`` above (:func:`crack_of` reads ``k``).

The equations are periodic in ``phi`` with :func:`period` ``2 pi / g``, ``g`` the greatest common
divisor of the orders present (a gate counts as order 1): ``pi`` for the seed's rotors, ``2 pi`` with a
crack.  Every operation on the matrices (turning, condensing, projecting) is linear, so it applies to
each part by itself and keeps its key.

Examples
--------
>>> import numpy as np
>>> mats = {"K0": np.eye(2), "K0c2": 0.5 * np.eye(2)}
>>> float(value(mats, "K0", [np.pi / 2])[0, 0, 0]), period(mats) == np.pi
(0.5, True)
>>> parse("K0s3|open:0.5")
('K0', 3, 's', 0.5)
>>> parse("K0|open:0.5|crack:1"), crack_of("K0|open:0.5|crack:1"), crack_of("K0|open:0.5")
(('K0', 0, None, 0.5), 1, None)
"""

from __future__ import annotations

import math
import re
from functools import lru_cache

import numpy as np

__all__ = ["BASES", "parse", "key", "parts", "weight", "value", "period", "is_periodic", "product",
           "HARMONIC", "crack_of"]

#: the coefficient matrices (longest names first, so that parsing takes the right prefix)
BASES = ("M", "D0", "D1", "K0", "K1", "K2", "K3")
_SUFFIX = re.compile(r"^(?:([cs])(\d+))?(?:\|open:([^|]+)(?:\|crack:(\d+))?)?$")
#: the order of the parts made by a frame change (cos 2 phi, sin 2 phi)
HARMONIC = 2


@lru_cache(maxsize=4096)  # called for every key on every evaluation: the keys are few and fixed
def parse(name: str):
    """``(base, order, kind, gate)`` of a key; ``(base, 0, None, None)`` for the constant part.

    ``kind`` is ``"c"``, ``"s"`` or None (order 0); ``gate`` the gate's ``theta`` or None.
    """
    for base in BASES:
        m = _SUFFIX.match(name[len(base):]) if name.startswith(base) else None
        if m is not None:
            break
    else:
        raise KeyError(f"not a coefficient or phase-part key: {name!r}")
    kind, order, gate, _ = m.groups()
    return base, int(order or 0), kind, (float(gate) if gate is not None else None)


def crack_of(name: str) -> int | None:
    """The crack ``k`` of a part gated by the response (``...|crack:{k}``), else None."""
    head, sep, k = name.rpartition("|crack:")
    return int(k) if sep and parse(name)[3] is not None else None


def key(base: str, order: int = 0, kind: str | None = None, gate: float | None = None,
        crack: int | None = None) -> str:
    """The key of a part (inverse of :func:`parse` and :func:`crack_of`); order 0 with no gate is ``base``."""
    trig = f"{kind}{int(order)}" if order else ""
    if crack is not None and gate is None:
        raise ValueError("key: a crack's response gate needs its weight-dominated gate theta")
    tail = f"|crack:{int(crack)}" if crack is not None else ""
    return base + trig + (f"|open:{float(gate)!r}" if gate is not None else "") + tail


def parts(mats: dict, base: str) -> list[str]:
    """The phase-part keys of ``base`` in ``mats`` (its constant part excluded)."""
    return [k for k in mats if k != base and k.startswith(base) and _is_part_of(k, base)]


def _is_part_of(name: str, base: str) -> bool:
    try:
        return parse(name)[0] == base
    except KeyError:
        return False


def weight(name: str, phases) -> np.ndarray:
    """The weight ``w(phi)`` of part ``name`` on ``phases`` (P,); a crack's response gate takes its
    weight-dominated phase gate (module notes).
    """
    _, order, kind, gate = parse(name)
    phases = np.asarray(phases, dtype=float)
    w = np.ones_like(phases)
    if order:
        w = np.cos(order * phases) if kind == "c" else np.sin(order * phases)
    if gate is not None:
        w = w * (np.cos(phases + gate) > 0.0)
    return w


def value(mats: dict, base: str, phases) -> np.ndarray:
    """``X(phi)`` (P, n, n) of ``base`` on ``phases`` (P,): its constant part plus every phase part."""
    phases = np.atleast_1d(np.asarray(phases, dtype=float)).ravel()
    out = np.broadcast_to(mats[base], (phases.size,) + np.shape(mats[base])).copy()
    for name in parts(mats, base):
        out += weight(name, phases)[:, None, None] * np.asarray(mats[name])
    return out


def _order(name: str) -> int:
    _, order, _, gate = parse(name)
    return 1 if gate is not None else order  # the gate has period 2 pi


def period(mats: dict) -> float:
    """The period in ``phi`` of the phase parts in ``mats``: ``2 pi / gcd(orders)``; ``pi`` if there are none
    (the seed's default, which time-invariant equations satisfy too).
    """
    g = 0
    for name in mats:
        if _is_part(name):
            g = math.gcd(g, _order(name))
    return 2.0 * math.pi / g if g else math.pi


def _is_part(name: str) -> bool:
    try:
        base, order, _, gate = parse(name)
    except KeyError:
        return False
    return bool(order) or gate is not None


def is_periodic(mats: dict, absmax) -> bool:
    """Whether any phase part in ``mats`` is nonzero (``absmax``: max |x| of a dense or sparse matrix)."""
    return any(_is_part(k) and absmax(v) > 0 for k, v in mats.items())


def product(a: str, b: str) -> list[tuple[float, str]]:
    """The weight of the product of two parts' weights, as ``[(coefficient, suffix), ...]``.

    ``a`` is a suffix of order 0 or ``c{k}``/``s{k}`` with an optional gate; ``b`` a trigonometric suffix
    without one (the frame change's ``c2``/``s2``).  Uses ``cos a cos b = (cos(a - b) + cos(a + b)) / 2`` etc.

    Examples
    --------
    >>> product("c1", "c2")
    [(0.5, 'c1'), (0.5, 'c3')]
    >>> product("s1|open:0.0", "c2")
    [(-0.5, 's1|open:0.0'), (0.5, 's3|open:0.0')]
    """
    _, ka, sa, gate = parse("K0" + a)
    crack = crack_of("K0" + a)
    _, kb, sb, gb = parse("K0" + b)
    if gb is not None:
        raise ValueError("product: the second factor must not be gated")
    if ka == 0 or kb == 0:
        order, kind = (kb, sb) if ka == 0 else (ka, sa)
        return [(1.0, key("", order, kind, gate, crack))]
    d, s = ka - kb, ka + kb
    out: list[tuple[float, int, str]] = []
    if sa == "c" and sb == "c":      # cos a cos b
        out = [(0.5, d, "c"), (0.5, s, "c")]
    elif sa == "s" and sb == "s":    # sin a sin b
        out = [(0.5, d, "c"), (-0.5, s, "c")]
    elif sa == "s" and sb == "c":    # sin a cos b
        out = [(0.5, d, "s"), (0.5, s, "s")]
    else:                            # cos a sin b = (sin(a + b) - sin(a - b)) / 2
        out = [(-0.5, d, "s"), (0.5, s, "s")]
    res = []
    for coef, order, kind in out:
        if order < 0:  # cos(-x) = cos x, sin(-x) = -sin x
            order, coef = -order, (coef if kind == "c" else -coef)
        if order == 0 and kind == "s":
            continue
        res.append((coef, key("", order, kind if order else None, gate, crack)))
    return res
