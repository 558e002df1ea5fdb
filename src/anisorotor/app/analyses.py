"""The analyses the page offers: each takes the raw case and the form's parameters, checks them as the
command line checks its options (the same limits, from :mod:`anisorotor.cases.requests`), and returns
``work(progress) -> (results, view)`` for a worker: the library's result objects (for the downloads)
and the plain data the page draws (:mod:`anisorotor.app.views`).

Parameters arrive as text or numbers from the forms; they are read with ``float``/``int`` and
compared with lists of choices, never evaluated.
"""

from __future__ import annotations

import math

import numpy as np

from anisorotor.analysis.stability import as_method, chart, stability
from anisorotor.cases.requests import RequestError, check_chart_size, check_table_range, count, finite_speed, positive
from anisorotor.cases.files import raw_builder
from anisorotor.app import views
from anisorotor.app.cases import LABEL, rotor_of, without_nulls
from anisorotor.analysis.floquet import floquet
from anisorotor.analysis.hill import hill
from anisorotor.analysis.modal import campbell, modal
from anisorotor.analysis.response import steady_state
from anisorotor.timedomain.simulate import simulate

FRAMES = ("auto", "rotating", "fixed")
METHODS = ("auto", "eigen", "floquet")
#: the steady-state response: one speed (``anisorotor response --speed``) or a sweep (``--from --to --steps``)
RESPONSE_MODES = ("sweep", "speed")


# ----------------------------------------------------------------- reading the form
def number(params: dict, key: str, default: float | None = None) -> float:
    """Parameter ``key`` as a float (``default`` when empty; refused when missing without one)."""
    value = params.get(key)
    if value is None or (isinstance(value, str) and not value.strip()):
        if default is None:
            raise RequestError(f"{key}: needed")
        return default
    if isinstance(value, bool):
        raise RequestError(f"{key}: expected a number, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise RequestError(f"{key}: expected a number, got {value!r}") from None


def optional_number(params: dict, key: str) -> float | None:
    value = params.get(key)
    if value is None or (isinstance(value, str) and not value.strip()):
        return None
    return number(params, key)


def integer(params: dict, key: str, default: int | None = None) -> int:
    value = number(params, key, None if default is None else float(default))
    if not (math.isfinite(value) and value == int(value)):
        raise RequestError(f"{key}: expected a whole number, got {params.get(key)!r}")
    return int(value)


def choice(params: dict, key: str, options, default: str) -> str:
    value = params.get(key) or default
    if value not in options:
        raise RequestError(f"{key}: one of {', '.join(options)}, got {value!r}")
    return str(value)


def flag(params: dict, key: str, default: bool = False) -> bool:
    """Parameter ``key`` as true or false (``default`` when missing or empty)."""
    value = params.get(key)
    if value is None or value == "":
        return default
    if value in (True, False, "true", "false", "on"):
        return value in (True, "true", "on")
    raise RequestError(f"{key}: expected true or false, got {value!r}")


def given(params: dict, key: str) -> bool:
    """Whether the form filled ``key`` (not missing, not empty)."""
    value = params.get(key)
    return value is not None and not (isinstance(value, str) and not value.strip())


def frame(params: dict) -> str | None:
    f = choice(params, "frame", FRAMES, "auto")
    return None if f == "auto" else f


def speed_range(params: dict) -> tuple[float, float]:
    lo, hi = finite_speed(number(params, "from"), "from"), finite_speed(number(params, "to"), "to")
    if not lo < hi:
        raise RequestError(f"to: need from < to, got {lo} and {hi}")
    return lo, hi


# ----------------------------------------------------------------- the analyses
def modal_job(raw: dict, params: dict):
    speed = finite_speed(number(params, "speed", 0.0), "speed")
    fr = frame(params)
    rotor = rotor_of(raw)

    def work(progress):
        res = modal(rotor, speed, frame=fr)
        return {"modal": res}, views.modal_view(res)

    return work


def campbell_job(raw: dict, params: dict):
    lo, hi = speed_range(params)
    steps = count(integer(params, "steps", 101), "steps", 2, 100_000)  # the command line's --steps
    fr = frame(params)
    rotor = rotor_of(raw)

    def work(progress):
        res = campbell(rotor, np.linspace(lo, hi, steps), frame=fr)
        return {"campbell": res}, views.campbell_view(res)

    return work


def mode_shape(raw, params) -> dict:
    """The shape of one mode at one speed, what a Campbell result shows of the mode and speed chosen on it: the
    modal analysis at ``speed`` (:func:`~anisorotor.analysis.modal.modal`, as the modal tab and ``anisorotor modal
    --speed``) in ``frame`` (the diagram's), mode ``mode`` numbered as its table numbers them (from 1); its row
    of the table and its shape (:func:`anisorotor.app.views.mode_at_speed_view`).
    """
    if not isinstance(params, dict):
        raise RequestError("params: expected a table of parameters")
    speed = finite_speed(number(params, "speed"), "speed")
    mode = integer(params, "mode", 1)
    fr = frame(params)
    res = modal(rotor_of(raw), speed, frame=fr)
    if not 1 <= mode <= len(res.pairs):
        raise RequestError(f"mode: the rotor has modes 1 to {len(res.pairs)} at {speed:g} rad/s, got {mode}")
    return views.mode_at_speed_view(res, mode)


def stability_method(method: str, rotors, **options):
    """The stability method of a request (``auto`` resolved for ``rotors``), a refusal as a field error."""
    try:
        return as_method(method, rotors, **options)
    except ValueError as exc:
        raise RequestError(str(exc)) from None


def stability_job(raw: dict, params: dict):
    lo, hi = speed_range(params)
    grid = None if optional_number(params, "grid") is None else count(integer(params, "grid"), "grid", 3, 1_000_000)
    method = choice(params, "method", METHODS, "auto")
    fr = frame(params)
    rotor = rotor_of(raw)
    check_table_range(rotor, lo, hi, "from/to")  # as the command line: refused now, not at the first speed outside
    chosen = stability_method(method, [rotor], grid=grid)

    def work(progress):
        res = stability(rotor, lo, hi, chosen, frame=fr, progress=progress)
        return {"stability": res}, views.stability_view(res)

    return work


def chart_job(raw: dict, params: dict, method: str | None = None):
    key = str(params.get("key") or "").strip()
    if not key:
        raise RequestError("key: the case key to vary, e.g. sections.flat.anisotropy")
    start, stop = number(params, "start"), number(params, "stop")
    n = count(integer(params, "values", 5), "values", 1, 100_000)  # the command line's --vary N
    steps = count(integer(params, "steps", 101), "steps", 2, 100_000)  # and --steps
    check_chart_size(n, steps, "steps")
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise RequestError(f"start: need finite start and stop, got {start} and {stop}")
    values = np.linspace(start, stop, n)
    normalized = flag(params, "normalized")
    lo, hi = speed_range(params)
    method = method or choice(params, "method", METHODS, "auto")
    build = raw_builder(without_nulls(raw), key, LABEL)
    build(values[0])  # the key checked with the first value: one clear message if it is wrong
    chosen = stability_method(method, (build(v) for v in values) if method == "auto" else ())

    def work(progress):
        res = chart(build, key, values, np.linspace(lo, hi, steps), chosen, normalized=normalized, progress=progress)
        return {"chart": res}, views.chart_view(res)

    return work


def floquet_job(raw: dict, params: dict):
    speed = finite_speed(number(params, "speed"), "speed", positive=True)
    accuracy = positive(number(params, "accuracy", 1e-8), "accuracy")
    fr = frame(params)
    rotor = rotor_of(raw)

    def work(progress):
        res = floquet(rotor, speed, frame=fr, accuracy=accuracy)
        return {"floquet": res}, views.floquet_view(res)

    return work


def hill_job(raw: dict, params: dict):
    speed = finite_speed(number(params, "speed"), "speed", positive=True)
    truncation = None if optional_number(params, "truncation") is None else count(
        integer(params, "truncation"), "truncation", 1, 200)
    fr = frame(params)
    rotor = rotor_of(raw)

    def work(progress):
        res = hill(rotor, speed, frame=fr, truncation=truncation)
        return {"hill": res}, views.hill_view(res)

    return work


def simulation_job(raw: dict, params: dict):
    mode = choice(params, "mode", ("speed", "run-up"), "speed")
    limit = optional_number(params, "limit")
    if limit is not None:
        positive(limit, "limit")
    if mode == "speed":
        w = finite_speed(number(params, "speed"), "speed", positive=True)
        kw = dict(speed=w, duration=positive(number(params, "duration"), "duration"))
    else:
        accel = number(params, "accel")
        lo, hi = finite_speed(number(params, "from", 0.0), "from"), finite_speed(number(params, "to"), "to")
        if not math.isfinite(accel) or (hi - lo) * accel <= 0:
            raise RequestError(f"accel: a run at {accel} rad/s^2 from {lo} never reaches {hi}")
        kw = dict(accel=accel, start_speed=lo, stop_speed=hi)
    rotor = rotor_of(raw)
    if not rotor.disks:
        raise RequestError("disks: the simulation records the disks; the case has none")
    disk = integer(params, "disk", -1)
    if not -len(rotor.disks) <= disk < len(rotor.disks):
        raise RequestError(f"disk: the case has {len(rotor.disks)} disk(s), got {disk}")

    def work(progress):
        # simulate refuses a run of too many steps (its own budget), naming the key

        res = simulate(rotor, limit=limit, progress=progress, **kw)
        return views.simulation_results(res, disk % len(rotor.disks), mode)

    return work


def response_speeds(params: dict) -> np.ndarray:
    """The speeds of a steady-state request, as ``anisorotor response`` reads them: ``speed`` (mode
    "speed", ``--speed``) or ``from``, ``to`` and ``steps`` (mode "sweep", ``--from --to --steps``, 101 steps
    by default), every speed finite and > 0. The form names its mode and sends the other mode's fields too,
    which are then left unread (as the simulation's); without ``mode`` the fields given decide, and a speed
    with a sweep is refused, as the command line refuses ``--speed`` with ``--from``.

    Examples
    --------
    >>> response_speeds({"speed": "60"}), response_speeds({"from": "10", "to": "20", "steps": "3"})
    (array([60.]), array([10., 15., 20.]))
    >>> response_speeds({"speed": "60", "from": "10"})
    Traceback (most recent call last):
    ...
    anisorotor.cases.requests.RequestError: speed: give one speed or a sweep (from, to, steps), not both
    """
    sweep = [k for k in ("from", "to", "steps") if given(params, k)]
    if not given(params, "mode") and given(params, "speed") and sweep:
        raise RequestError("speed: give one speed or a sweep (from, to, steps), not both")
    mode = choice(params, "mode", RESPONSE_MODES, "speed" if given(params, "speed") else "sweep")
    if mode == "speed":
        return np.array([finite_speed(number(params, "speed"), "speed", positive=True)])
    lo = finite_speed(number(params, "from"), "from", positive=True)
    hi = finite_speed(number(params, "to"), "to", positive=True)
    if not lo < hi:
        raise RequestError(f"to: need from < to, got {lo} and {hi}")
    return np.linspace(lo, hi, count(integer(params, "steps", 101), "steps", 2, 100_000))


def response_job(raw: dict, params: dict):
    """The periodic steady state of the disks (:func:`anisorotor.analysis.response.steady_state`), as ``anisorotor
    response``: the speeds of :func:`response_speeds`, ``orders`` (0..N reported, default 3, at most 64),
    ``harmonics`` (the truncation H, 1 to 512; empty: doubled until converged), and ``gravity`` and
    ``unbalance`` (the loads, both on by default; ``gravity`` off is ``--no-gravity``).
    """
    speeds = response_speeds(params)
    orders = count(integer(params, "orders", 3), "orders", 0, 64)
    harmonics = None if not given(params, "harmonics") else count(integer(params, "harmonics"), "harmonics", 1, 512)
    gravity, unbalance = flag(params, "gravity", True), flag(params, "unbalance", True)
    if not (gravity or unbalance):
        raise RequestError("unbalance: with neither gravity nor unbalance nothing drives the rotor; tick one")
    rotor = rotor_of(raw)
    if not rotor.disks:
        raise RequestError("disks: the steady state is the disks' response; the case has none")

    def work(progress):
        res = steady_state(rotor, speeds, orders=orders, harmonics=harmonics, gravity=gravity, unbalance=unbalance,
                           progress=progress)
        return {"response": res}, views.response_view(res)

    return work


#: analysis name -> the function that checks a request and returns its work
ANALYSES = {
    "modal": modal_job,
    "campbell": campbell_job,
    "stability": stability_job,
    "chart": chart_job,
    "floquet": floquet_job,
    "hill": hill_job,
    "floquet-chart": lambda raw, params: chart_job(raw, params, method="floquet"),
    "simulation": simulation_job,
    "response": response_job,
}


def prepare(analysis: str, raw, params):
    """The checked work of one analysis request (raises ``ValueError`` naming the field at fault)."""
    if analysis not in ANALYSES:
        raise RequestError(f"analysis: one of {', '.join(ANALYSES)}, got {analysis!r}")
    if not isinstance(params, dict):
        raise RequestError("params: expected a table of parameters")
    return ANALYSES[analysis](raw, params)
