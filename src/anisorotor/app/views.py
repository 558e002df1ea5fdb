"""What the page draws of each result: plain data for Plotly.js figures (``{"data": [...], "layout":
{...}}``, zoom and hover in the browser), a summary for the page, and the result's ``to_dict()``
(what the command line prints with ``--json``). Long series are thinned for the browser only: the
downloads carry every point.
"""

from __future__ import annotations

import numpy as np

from anisorotor.cases.requests import plain
from anisorotor.timedomain.simulate import one_sided
from anisorotor.timedomain.spectral import amplitude_spectrum, spectrogram

#: the most points of one trace sent to the browser
MAX_POINTS = 4000


def _thin(*arrays, limit: int = MAX_POINTS):
    n = len(arrays[0])
    step = max(1, int(np.ceil(n / limit)))
    return [np.asarray(a)[::step] for a in arrays]


def figure(data, title: str, xlabel: str, ylabel: str, **layout) -> dict:
    base: dict = {"title": {"text": title, "font": {"size": 14}}, "xaxis": {"title": {"text": xlabel}},
            "yaxis": {"title": {"text": ylabel}}, "margin": {"l": 60, "r": 20, "t": 40, "b": 50},
            "hovermode": "closest", "legend": {"font": {"size": 10}}}
    for k, v in layout.items():
        base[k] = {**base.get(k, {}), **v} if isinstance(v, dict) and isinstance(base.get(k), dict) else v
    return plain({"data": data, "layout": base})


def _shade(intervals, ymax: float = 1.0) -> list:
    """Intervals (unstable speeds, a run's stator contacts) as shaded rectangles over the whole height of a
    Plotly plot.
    """
    return [{"type": "rect", "xref": "x", "yref": "paper", "x0": a, "x1": b, "y0": 0, "y1": ymax,
             "fillcolor": "rgba(214,39,40,0.18)", "line": {"width": 0}} for a, b in intervals]


def _mode_row(res, mode: int, i: int) -> dict:
    """The modal table's row of eigenvalue ``i`` of the modal result ``res``, mode number ``mode``."""
    lam = res.eigenvalues[i]
    tiny = 1e-9 * max(1.0, float(np.max(np.abs(res.eigenvalues))))  # round-off shown as 0, as `anisorotor modal`
    return {"mode": mode, "re": 0.0 if abs(lam.real) < tiny else lam.real, "im": lam.imag,
            "whirl": "forward" if res.whirl[i] > 0 else "backward",
            "fixed": abs(abs(lam.imag) + res.whirl[i] * res.speed)}


def mode_at_speed_view(res, mode: int) -> dict:
    """Mode ``mode`` (numbered as the modal table at that speed numbers them, from 1) of the modal result ``res``:
    its row of the table and its shape (:func:`mode_shape_3d`), what a Campbell result shows of a chosen mode at a
    chosen speed.
    """
    i = res.pairs[mode - 1]
    return plain({"speed": res.speed, "frame": res.frame, "modes": len(res.pairs), **_mode_row(res, mode, i),
                  "figure": mode_shape_3d(res, [i], [mode], menu=False)})


def modal_view(res, modes: int = 6) -> dict:
    p = res.pairs
    rows = [_mode_row(res, k + 1, i) for k, i in enumerate(p)]
    n = min(modes, len(p))
    data: list = []
    layout: dict = {}
    for k, i in enumerate(p[:n]):
        nodes, z, e = res.shape(i)
        x = res.positions[nodes] if res.positions is not None else nodes
        scale = max(float(np.max(np.abs(z))), float(np.max(np.abs(e))), 1e-300)
        ax = "" if k == 0 else str(k + 1)
        for amp, name, dash in ((z, "|zeta|", "solid"), (e, "|eta|", "dash")):
            data.append({"x": x, "y": np.abs(amp) / scale, "mode": "lines+markers", "name": f"mode {k + 1} {name}",
                         "xaxis": f"x{ax}", "yaxis": f"y{ax}", "line": {"dash": dash},
                         "legendgroup": str(k)})
        top = 1 - k / n
        layout[f"yaxis{ax}"] = {"domain": [top - 1 / n + 0.06, top], "range": [-0.05, 1.1],
                                "title": {"text": f"mode {k + 1}", "font": {"size": 10}}}
        layout[f"xaxis{ax}"] = {"anchor": f"y{ax}", "matches": "x" if k else None,
                                "showticklabels": k == n - 1, "title": {"text": "x [m]" if k == n - 1 else ""}}
    fig = figure(data, f"mode shapes at Omega = {res.speed:g} rad/s ({res.frame} frame)", "x [m]", "", **layout)
    fig["layout"]["height"] = 150 * n + 80
    return {"summary": {"rows": rows, "stable": res.is_stable, "max_growth": res.max_growth, "frame": res.frame},
            "figures": {"modes": fig, "shape3d": mode_shape_3d(res, p[:n])}, "json": plain(res.to_dict())}


#: snapshots of a mode's deflected line over one period of its motion, drawn as a 3D line each
SNAPSHOTS = 12


def mode_shape_3d(res, pairs, numbers=None, menu: bool = True) -> dict:
    """The shapes of the modes ``pairs`` (eigenvalue indices of the modal result ``res``; numbered ``numbers``, by
    default 1, 2, ...) as 3D lines along the shaft (:func:`shapes_3d`), each titled with its frequency and whirl
    direction.
    """
    shapes = []
    for k, i in zip(numbers or range(1, len(pairs) + 1), pairs):
        nodes, z, e = res.shape(i)
        x = res.positions[nodes] if res.positions is not None else nodes.astype(float)
        whirl = "forward" if res.whirl[i] > 0 else "backward"
        shapes.append((f"mode {k}", x, z, e, f"mode {k}: Im(lambda) = {res.eigenvalues[i].imag:.4g} rad/s, "
                                             f"{whirl} whirl at Omega = {res.speed:g} rad/s ({res.frame} frame)"))
    return shapes_3d(shapes, menu)


def dominant_shape_3d(res) -> dict:
    """The shape of a Floquet or Hill result's dominant multiplier (``res.dominant``, its solution at phase 0)
    drawn as a mode shape (:func:`shapes_3d`), titled with the multiplier and its whirl direction.
    """
    d = res.dominant
    x = d.positions if d.positions is not None else d.nodes.astype(float)
    whirl = f"{d.whirl} whirl" if d.whirl else "no whirl (the solution does not turn)"
    note = ("; every multiplier on the unit circle: round-off picks this one" if res.classification == "metastable"
            else "")
    title = (f"dominant multiplier mu = {d.multiplier.real:.6f} {d.multiplier.imag:+.6f}i, |mu| = "
             f"{abs(d.multiplier):.9f}<br>{whirl} ({res.frame} frame); its solution at phase 0{note}")
    fig = shapes_3d([("dominant", x, d.zeta, d.eta, title)], menu=False)
    fig["layout"]["margin"]["t"] = 60  # the title's two lines
    return fig


def shapes_3d(shapes, menu: bool = True) -> dict:
    """Shapes ``(label, x, zeta, eta, title)`` (complex displacements of each node in both planes) as 3D lines along
    the shaft: the deflected line ``(x, Re(zeta e^{i phi}), Re(eta e^{i phi}))`` at :data:`SNAPSHOTS` phases of its
    motion (the first bold) and each node's orbit, both planes at once, scaled to the largest amplitude; one shape
    shown at a time, chosen from a menu (Plotly's updatemenus; none without ``menu``).
    """
    data: list = []
    owner: list[int] = []
    phases = np.linspace(0.0, 2.0 * np.pi, SNAPSHOTS, endpoint=False)
    around = np.linspace(0.0, 2.0 * np.pi, 61)
    for k, (_, x, z, e, _) in enumerate(shapes):
        scale = max(float(np.max(np.abs(z))), float(np.max(np.abs(e))), 1e-300)
        z, e = z / scale, e / scale
        for j, ph in enumerate(phases):
            turn = np.exp(1j * ph)
            data.append({"type": "scatter3d", "mode": "lines", "x": x, "y": (z * turn).real, "z": (e * turn).real,
                         "line": {"width": 6 if j == 0 else 2, "color": "#1f77b4" if j == 0 else "#9ecae1"},
                         "name": "deflected line" if j == 0 else f"phase {ph:.2f}", "showlegend": j == 0,
                         "visible": k == 0})
            owner.append(k)
        orbit = np.exp(1j * around)
        for node_x, zz, ee in zip(x, z, e):
            data.append({"type": "scatter3d", "mode": "lines", "x": np.full(around.size, node_x),
                         "y": (zz * orbit).real, "z": (ee * orbit).real, "line": {"width": 1, "color": "#d62728"},
                         "name": "node orbits", "showlegend": False, "visible": k == 0})
            owner.append(k)
    buttons = [{"label": label, "method": "update",
                "args": [{"visible": [o == k for o in owner]}, {"title": {"text": title}}]}
               for k, (label, _, _, _, title) in enumerate(shapes)]
    fig = figure(data, shapes[0][4] if shapes else "no mode", "x [m]", "")
    fig["layout"].update(scene={"xaxis": {"title": {"text": "x [m]"}}, "yaxis": {"title": {"text": "zeta"}},
                                "zaxis": {"title": {"text": "eta"}}, "aspectmode": "manual",
                                "aspectratio": {"x": 2.0, "y": 0.8, "z": 0.8},
                                "camera": {"eye": {"x": 0.5, "y": -2.3, "z": 1.1}}},
                         updatemenus=[{"buttons": buttons, "direction": "down", "x": 1.0, "y": 1.0,
                                       "xanchor": "right", "showactive": True}] if menu else [],
                         height=460)
    return plain(fig)


def _mode_numbers(lam) -> dict:
    """Column -> mode number, as the modal table numbers the modes at that speed (ascending Im(lambda) > 0,
    from 1); a column of Im(lambda) < 0 there takes the number of its conjugate.
    """
    up = sorted((j for j in range(lam.size) if lam[j].imag >= 0), key=lambda j: lam[j].imag)
    number = {j: k + 1 for k, j in enumerate(up)}
    for j in range(lam.size):
        if j not in number:
            number[j] = number[min(up, key=lambda i: abs(lam[i] - np.conj(lam[j])))]
    return number


#: the most eigenvalues of a Campbell diagram (speeds times columns) whose points are numbered as the modal table
#: numbers the modes at their speed (what a click on the diagram asks the shape of)
MAX_NUMBERED = 200_000


def campbell_view(res) -> dict:
    w = res.whirl_speeds
    fwd = res.whirl > 0
    data = []
    cols = [j for j in range(w.shape[1]) if not np.all(res.eigenvalues[:, j].imag < 0)]  # one of each pair
    number = _mode_numbers(res.eigenvalues[0])
    # each point's mode number at its speed, which a click on it asks the shape of (a long diagram: none)
    at = [_mode_numbers(row) for row in res.eigenvalues] if res.eigenvalues.size <= MAX_NUMBERED else None
    # a pair's fixed-frame whirl speed as the modal table gives it: Im + Omega where it whirls forward, |Im - Omega|
    # (its conjugate's) where backward; the column of Im >= 0 is drawn, and Im + Omega there was a backward mode's
    # other component (1165 rad/s for model3's mode 4 at 70 rad/s, where the table says 1025)
    shift = w - res.eigenvalues.imag
    for j in cols:
        color = "#1f77b4" if fwd[len(fwd) // 2, j] else "#d62728"
        y = np.abs(res.eigenvalues[:, j].imag + np.where(fwd[:, j], 1.0, -1.0) * shift[:, j])
        data.append({"x": res.speeds, "y": y, "mode": "lines", "line": {"color": color, "width": 1.5},
                     "name": f"mode {number[j]} ({'forward' if color == '#1f77b4' else 'backward'})",
                     **({} if at is None else {
                         "customdata": [a[j] for a in at],
                         "hovertemplate": "Omega %{x:.4g} rad/s<br>%{y:.4g} rad/s<br>mode %{customdata} at this "
                                          "speed<extra>%{fullData.name}</extra>"})})
    data.append({"x": res.speeds, "y": res.speeds, "mode": "lines", "name": "Omega", "line": {"color": "gray",
                 "dash": "dot"}})
    decay = [{"x": res.speeds, "y": res.eigenvalues[:, j].real, "mode": "lines", "name": f"mode {number[j]}",
              "line": {"width": 1}} for j in cols]
    return {"summary": {"speeds": len(res.speeds), "omega1": res.omega1, "frame": res.frame},
            "plot": {"campbell": {"units": "rad/s"}},  # the download on the page's axes
            # what the page asks a mode shape at (/api/shape): one of the speeds, in the diagram's frame
            "shape": {"speeds": res.speeds, "frame": res.frame, "modes": res.eigenvalues.shape[1] // 2},
            "figures": {"campbell": figure(data, "Campbell diagram (fixed-frame whirl speeds; blue forward, red "
                                                 "backward)", "Omega [rad/s]", "whirl speed [rad/s]"),
                        "decay": figure(decay, "decay rates", "Omega [rad/s]", "Re(lambda) [1/s]")},
            "json": None}


def stability_view(res) -> dict:
    fig = figure([{"x": res.speeds, "y": res.growth, "mode": "lines", "name": "max Re(lambda)"}],
                 f"largest real part over speed ({res.method}); unstable intervals shaded", "Omega [rad/s]",
                 "max Re(lambda) [1/s]", shapes=_shade(res.unstable))
    w1 = res.natural_frequencies[0] if len(res.natural_frequencies) else float("nan")
    return {"summary": {"unstable": [[a, b, a / w1, b / w1] for a, b in res.unstable], "method": res.method,
                        "natural_frequencies": res.natural_frequencies, "range": [res.lo, res.hi]},
            "plot": {"stability": {"units": "rad/s"}},  # the download on the page's axes
            "figures": {"growth": fig}, "json": plain(res.to_dict())}


def chart_view(res) -> dict:
    unit = "Omega / omega_1" if res.normalized else "Omega [rad/s]"
    z = res.unstable.astype(int)
    data = [{"type": "heatmap", "x": res.speeds, "y": res.values, "z": z, "zmin": 0, "zmax": 1, "showscale": False,
             "colorscale": [[0, "#f4f4f4"], [1, "#d62728"]], "name": "unstable",
             "hovertemplate": "speed %{x}<br>value %{y}<br>unstable %{z}<extra></extra>"}]
    rho = getattr(res, "spectral_radius", None)
    extra = {}
    if rho is not None or res.growth is not None:
        what, vals = ("spectral radius", rho) if rho is not None else ("max Re(lambda) [1/s]", res.growth)
        extra = {"measure": figure([{"type": "heatmap", "x": res.speeds, "y": res.values, "z": vals,
                                     "colorbar": {"title": {"text": what}}}], what, unit, res.key)}
    return {"summary": {"values": len(res.values), "speeds": len(res.speeds), "unstable_points":
                        int(res.unstable.sum()), "method": res.method},
            "figures": {"chart": figure(data, f"stability chart ({res.method}): red unstable", unit, res.key),
                        **extra},
            "json": None}


def _multipliers_view(res, title: str) -> dict:
    """The multipliers of a Floquet or Hill result in the complex plane and as a table, with what both report."""
    t = np.linspace(0, 2 * np.pi, 181)
    mu = res.multipliers
    data = [{"x": np.cos(t), "y": np.sin(t), "mode": "lines", "name": "unit circle", "line": {"color": "gray"}},
            {"x": mu.real, "y": mu.imag, "mode": "markers", "name": "multipliers mu", "marker": {"size": 8},
             "text": [f"|mu| = {abs(m):.9f}" for m in mu]}]
    fig = figure(data, f"{title} at Omega = {res.speed:g} rad/s: {res.classification}", "Re(mu)", "Im(mu)",
                 yaxis={"scaleanchor": "x"})
    rows = [{"k": k + 1, "re": m.real, "im": m.imag, "abs": abs(m), "lre": lam.real, "lim": lam.imag}
            for k, (m, lam) in enumerate(zip(mu, res.exponents))]
    figures = {"multipliers": fig}
    dominant = None
    if res.dominant is not None:  # the dominant multiplier's solution, drawn as a mode shape
        figures["shape3d"] = dominant_shape_3d(res)
        m = res.dominant.multiplier
        dominant = {"whirl": res.dominant.whirl, "re": m.real, "im": m.imag, "abs": float(np.abs(m))}
    return {"summary": {"rows": rows, "spectral_radius": res.spectral_radius, "classification": res.classification,
                        "period": res.period, "frame": res.frame, "dominant": dominant},
            "figures": figures, "json": plain(res.to_dict())}


def floquet_view(res) -> dict:
    view = _multipliers_view(res, "Floquet multipliers")
    view["summary"]["steps"] = res.steps
    return view


def hill_view(res) -> dict:
    """Hill's multipliers at one speed, drawn and tabulated as the Floquet ones are, with the truncation used."""
    view = _multipliers_view(res, f"Hill's multipliers (harmonics -{res.truncation}..{res.truncation})")
    view["summary"].update(truncation=res.truncation, truncation_change=res.truncation_change)
    return view


def simulation_results(res, disk: int, mode: str):
    """(results, view) of a simulation: the run, its orbit and its spectrum (a constant-speed run's amplitude
    spectrum of z over its last three quarters; a run-up's spectrogram).
    """
    t = res.time[0]
    ok = np.isfinite(t)
    t, z, y, w = t[ok], res.z[0][ok][:, disk], res.y[0][ok][:, disk], res.speed[0][ok]
    r = np.hypot(z, y)
    tt, rr, ww = _thin(t, r, w)
    spans = res.contacts[0] if res.contacts else []
    touched = f", {sum(c.touches for c in spans)} stator touches (shaded)" if spans else ""
    hist = figure([{"x": tt, "y": rr, "mode": "lines", "name": "radial amplitude [m]"},
                   {"x": tt, "y": ww, "mode": "lines", "name": "Omega [rad/s]", "yaxis": "y2",
                    "line": {"color": "gray", "dash": "dot"}}],
                  f"disk at node {res.disk_nodes[disk]}: {res.status[0]}{touched}", "t [s]", "sqrt(y^2 + z^2) [m]",
                  yaxis2={"overlaying": "y", "side": "right", "title": {"text": "Omega [rad/s]"}},
                  shapes=_shade([(c.start_time, c.end_time) for c in spans]))
    sel = slice(len(t) // 4, None) if mode == "speed" else slice(None)
    oy, oz = _thin(y[sel], z[sel])
    orbit = figure([{"x": oy, "y": oz, "mode": "lines", "name": "orbit", "line": {"width": 1}}],
                   "orbit, fixed frame" + (" (last three quarters of the run)" if mode == "speed" else ""),
                   "y [m]", "z [m]", yaxis={"scaleanchor": "x"})
    results = {"simulation": res}
    if mode == "speed" and len(t) >= 32:
        zs = z[len(t) // 4:]
        f, a = amplitude_spectrum(zs, float(np.median(np.diff(t))))
        keep = f <= 10 * w[-1] / (2 * np.pi)  # up to the tenth order of the speed
        spec = figure([{"x": f[keep], "y": a[keep], "mode": "lines", "name": "|Z(f)|"}],
                      "amplitude spectrum of z (up to 10 x Omega)", "f [Hz]", "amplitude [m]", yaxis={"type": "log"})
    else:
        sg = spectrogram(res, disk=disk)
        results["spectrogram"] = sg
        spec = figure([{"type": "heatmap", "x": sg.speeds, "y": sg.frequencies, "z": np.log10(sg.amplitude + 1e-30),
                        "colorbar": {"title": {"text": "log10 amplitude [m]"}}}], "spectrogram of z",
                      "Omega [rad/s]", "f [Hz]")
    view = {"summary": plain(res.to_dict()), "figures": {"history": hist, "orbit": orbit, "spectrum": spec},
            "json": plain(res.to_dict())}
    return results, view


#: the colours of the orders 0, 1, 2, ... in a Bode plot (z solid, y dashed in the same colour)
ORDER_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f")
#: the most speeds of a sweep whose JSON (``anisorotor response --json``) is sent to the page: beyond, the
#: downloads carry it
MAX_JSON_SPEEDS = 1000


def unstable_runs(speeds, stable) -> list:
    """Runs of consecutive unstable speeds as ``(first, last, x0, x1)``: the first and last unstable grid
    speeds and the span shaded for them (halfway to the stable neighbours, as the library's Bode plot).

    Examples
    --------
    >>> unstable_runs(np.array([1.0, 2.0, 3.0, 4.0, 5.0]), np.array([True, False, False, True, False]))
    [(2.0, 3.0, 1.5, 3.5), (5.0, 5.0, 4.5, 5.0)]
    """
    out, bad, n = [], ~np.asarray(stable, dtype=bool), len(speeds)
    j = 0
    while j < n:
        if not bad[j]:
            j += 1
            continue
        i = j
        while j + 1 < n and bad[j + 1]:
            j += 1
        x0 = speeds[i] if i == 0 else 0.5 * (speeds[i - 1] + speeds[i])
        x1 = speeds[j] if j == n - 1 else 0.5 * (speeds[j] + speeds[j + 1])
        out.append((float(speeds[i]), float(speeds[j]), float(x0), float(x1)))
        j += 1
    return out


def _bode(res) -> dict:
    """One-sided amplitude of every order against speed, one panel per disk: z solid, y dashed."""
    n = len(res.nodes)
    few = res.speeds.size < 30
    data: list = []
    layout: dict = {}
    for d, node in enumerate(res.nodes):
        (az, _), (ay, _) = one_sided(res.z[:, d]), one_sided(res.y[:, d])  # NaN at the unstable speeds: gaps
        ax = "" if d == 0 else str(d + 1)
        for p in res.orders.tolist():
            color = ORDER_COLORS[p % len(ORDER_COLORS)]
            for amp, name, dash in ((az, "z", "solid"), (ay, "y", "dash")):
                x, a = _thin(res.speeds, amp[:, p])
                data.append({"x": x, "y": a, "mode": "lines+markers" if few else "lines", "name": f"{p}x {name}",
                             "line": {"color": color, "dash": dash}, "marker": {"size": 4},
                             "legendgroup": f"{p}{name}", "showlegend": d == 0, "xaxis": f"x{ax}", "yaxis": f"y{ax}"})
        top = np.nanmax(np.r_[az.ravel(), ay.ravel(), 0.0])
        top = float(top) if np.isfinite(top) else 0.0
        yax: dict = {"type": "log", "domain": [1 - (d + 1) / n + (0.08 if n > 1 else 0), 1 - d / n],
                     "title": {"text": f"node {node} [m]" if n > 1 else "one-sided amplitude [m]"}}
        if top > 0:  # round-off (a static y of 1e-20 m) would stretch the axis, as in the library's plot
            yax["range"] = [np.log10(top) - 6, np.log10(3 * top)]
        layout[f"yaxis{ax}"] = yax
        layout[f"xaxis{ax}"] = {"anchor": f"y{ax}", "matches": "x" if d else None, "showticklabels": d == n - 1,
                                "title": {"text": "Omega [rad/s]" if d == n - 1 else ""}}
    shapes = _shade([(x0, x1) for _, _, x0, x1 in unstable_runs(res.speeds, res.stable)])
    fig = figure(data, "steady state: one-sided amplitude of each order (z solid, y dashed); unstable speeds "
                       "shaded, no steady state there", "Omega [rad/s]", "", shapes=shapes, **layout)
    fig["layout"]["height"] = max(420, 260 * n + 80)
    return fig


def _orbits(res) -> dict:
    """The orbit of every disk over one revolution at the (one) speed, y against z as the library's orbit
    plot, with a ring where the rotation angle phi is 0.
    """
    data = []
    for d, node in enumerate(res.nodes):
        z, y = res.orbit(0, d)
        color = ORDER_COLORS[d % len(ORDER_COLORS)]
        data.append({"x": z, "y": y, "mode": "lines", "name": f"node {node}", "line": {"color": color},
                     "legendgroup": str(node)})
        data.append({"x": z[:1], "y": y[:1], "mode": "markers", "name": f"node {node}, phi = 0",
                     "marker": {"size": 8, "symbol": "circle-open", "color": color}, "legendgroup": str(node),
                     "showlegend": False})
    return figure(data, f"orbit over one revolution at Omega = {res.speeds[0]:g} rad/s (fixed frame)", "z [m]",
                  "y [m]", yaxis={"scaleanchor": "x"})


def response_view(res) -> dict:
    """The periodic steady state: at one speed the harmonics of every disk (order, z and y amplitude and
    phase, peak) and their orbits, or that there is no steady state (an unstable speed); over a sweep the
    Bode plot and the unstable speeds. ``json``: ``res.to_dict()`` (``anisorotor response --json``).
    """
    json = plain(res.to_dict()) if res.speeds.size <= MAX_JSON_SPEEDS else None
    if res.speeds.size == 1:
        one = res.at(0)
        summary = {"kind": "speed", "speed": one["speed"], "stable": one["stable"],
                   "spectral_radius": res.spectral_radius[0], "harmonics": res.harmonics[0],
                   "convergence": res.convergence[0], "disks": one["disks"]}
        return {"summary": plain(summary), "figures": {"orbit": _orbits(res)} if one["stable"] else {},
                "json": json}
    peaks = []
    for d, node in enumerate(res.nodes):
        ok = np.isfinite(res.peak[:, d])
        s = int(np.flatnonzero(ok)[np.argmax(res.peak[ok, d])]) if ok.any() else None
        peaks.append({"node": node, "peak": None if s is None else res.peak[s, d],
                      "speed": None if s is None else res.speeds[s]})
    summary = {"kind": "sweep", "speeds": res.speeds.size, "range": [res.speeds[0], res.speeds[-1]],
               "unstable": [[a, b] for a, b, _, _ in unstable_runs(res.speeds, res.stable)],
               "unstable_speeds": int((~res.stable).sum()), "peaks": peaks, "json_sent": json is not None}
    return {"summary": plain(summary), "figures": {"bode": _bode(res)}, "json": json}
