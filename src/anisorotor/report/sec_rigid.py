"""Report sections of the rigid-bearing rotor: Tables 2.2-2.4, C.1-C.5, 4.1-4.2; Figs. 2.12-2.16, 3.3-3.10, 4.12."""

from __future__ import annotations

import numpy as np

from anisorotor.cases.data import reference_rows
from anisorotor.cases.files import case_builder, load_case
from anisorotor.analysis.modal import campbell, natural_frequencies
from anisorotor.plotting.modal import plot_campbell, plot_chart
from anisorotor.analysis.eigen_stability import stability_chart, unstable_intervals
from anisorotor.report.base import (
    SEED_DISK_MASS,
    SEED_DISK_RADIUS,
    Figure,
    Row,
    Section,
    Summary,
    Table,
    disk_inertia,
    fitted_note,
    sci,
)
from anisorotor.model.elements import RigidSupport, twisted_shaft
from anisorotor.model.rotor import Rotor
from anisorotor.plotting.modal import plot_rotor

HZ = 2.0 * np.pi

# Published values: the package's one copy of the seed's tables (anisorotor/data/reference/*.csv),
# which the tests read too.


def _areas(row):
    """Areas I-III of a two-disk row: (lower, upper) or None where the seed has none."""
    return tuple((float(row[f"area{k}_lower"]), float(row[f"area{k}_upper"])) if row[f"area{k}_lower"] else None
                 for k in (1, 2, 3))


def _two_disk_table(name, key):
    table = {}
    for row in reference_rows(name):
        table.setdefault(int(row[key]), {})[float(row["mu_w"])] = (
            tuple(float(row[f"omega{k}"]) for k in (1, 2, 3, 4)), _areas(row))
    return table


TABLE_2 = [  # model, mu, omega1, omega2, lower, upper
    (int(r["model"]), float(r["mu_w"]), float(r["omega1"]), float(r["omega2"]), float(r["lower_boundary"]),
     float(r["upper_boundary"])) for r in reference_rows("single_disk_rigid.csv")]
TABLE_C = _two_disk_table("two_disk_rigid.csv", "model")  # model -> {mu: (omega1..4, areas)}
TWISTED = _two_disk_table("twisted_two_disk_rigid.csv", "elements")  # elements -> {mu: (omega1..4, areas)}


def _mu(case, mu, theta=None):
    """The case at shaft anisotropy ``mu``; with ``theta``, every disk's Theta_p set to it (Theta_a follows
    by the case's ``inertia_ratio``).
    """
    overrides = [f"sections.flat.anisotropy={mu}"]
    if theta is not None:
        overrides += [f"disks.{k}.polar_inertia={theta}" for k in range(len(load_case(case).disks))]
    return load_case(case, overrides)


def _failed(name, published, unit, why, tolerance=None, kind="seed"):
    return Row(name, published, None, unit, tolerance, kind=kind, failure=why)


def _table_2(theta=None):
    rows = []
    for model, mu, w1, w2, lo, hi in TABLE_2:
        res = unstable_intervals(_mu(f"model{model}", mu, theta), 0.0, 400.0)
        tag = f"model {model}, mu_W {mu}"
        rows += [Row(f"{tag}: omega_1", w1, res.natural_frequencies[0], "rad/s", 1e-3),
                 Row(f"{tag}: omega_2", w2, res.natural_frequencies[1], "rad/s", 1e-3)]
        if len(res.unstable) == 1:
            (a, b), = res.unstable
            rows += [Row(f"{tag}: lower boundary", lo, a, "rad/s", 1e-3),
                     Row(f"{tag}: upper boundary", hi, b, "rad/s", 1e-3)]
        else:
            why = f"{len(res.unstable)} unstable areas computed, 1 published"
            rows += [_failed(f"{tag}: lower boundary", lo, "rad/s", why, 1e-3),
                     _failed(f"{tag}: upper boundary", hi, "rad/s", why, 1e-3)]
    return Table("Tables 2.2-2.4", "Natural frequencies and unstable-area boundaries of the single-disk models "
                 "1-4 at mu_W = 0.2, 0.3, 0.5 (rigid bearings, undamped).", rows, fitted_note())


def _two_disk_rows(case, tag, published, kind="seed"):
    """Rows of one published two-disk row; where the number of unstable areas differs from the seed's,
    the areas are failures (which computed area is which published one is then unknown).
    """
    (ws, areas) = published
    res = unstable_intervals(case, 0.0, 1200.0)
    rows = [Row(f"{tag}: omega_{k + 1}", w, res.natural_frequencies[k], "rad/s", 1e-3, kind=kind)
            for k, w in enumerate(ws)]
    got = list(res.unstable)
    named = [(k, a) for k, a in enumerate(areas) if a is not None]
    why = f"{len(got)} unstable areas computed, {len(named)} published"
    for j, (k, (lo, hi)) in enumerate(named):
        area = f"{tag}: area {'I' * (k + 1)}"
        if len(got) == len(named):
            rows += [Row(f"{area} lower", lo, got[j][0], "rad/s", 1e-3, kind=kind),
                     Row(f"{area} upper", hi, got[j][1], "rad/s", 1e-3, kind=kind)]
        else:
            rows += [_failed(f"{area} lower", lo, "rad/s", why, 1e-3, kind),
                     _failed(f"{area} upper", hi, "rad/s", why, 1e-3, kind)]
    rows.append(Row(f"{tag}: number of unstable areas", len(named), len(got), "", 0.0, kind="derived"))
    return rows


def _table_c(quick, theta=None):
    rows = []
    for model, by_mu in TABLE_C.items():
        for mu, pub in by_mu.items():
            if quick and mu != 0.3:
                continue
            rows += _two_disk_rows(_mu(f"model{model}", mu, theta), f"model {model}, mu_W {mu}", pub)
    return Table("Tables C.1-C.3", "Two disks, three shaft elements (models 5-10): natural frequencies and the "
                 "boundaries of unstable areas I-III" + (" (quick: mu_W = 0.3 only)." if quick else "."), rows,
                 fitted_note())


def _table_twisted(theta=None):
    rows = []
    for n, by_mu in TWISTED.items():
        for mu, pub in by_mu.items():
            reprint = n == 3 and TABLE_C[7].get(mu) == pub  # the seed prints model 7's row again
            rows += _two_disk_rows(_mu(f"twisted{n}", mu, theta), f"{n} elements, mu_W {mu}", pub,
                                   "derived" if reprint else "seed")
    return Table("Tables C.4-C.5", "The twisted shaft (0..60 deg) with 3, 6 and 24 elements.", rows,
                 "Orientations run linearly from 0 on the first element to 60 deg on the last; the seed's "
                 "3-element rows reprint model 7's (Table C.1-C.3) and are counted as derived. " + fitted_note())


def _table_values(tables):
    """The published table values of Tables 2.2-2.4, C.1-C.5 (not the numbers of areas)."""
    return [(t.label, r) for t in tables for r in t.rows if not r.name.endswith("number of unstable areas")]


def _band_counts(values):
    """[values, within 0.1 %, 1 %, 5 %, not computed, worst (text)] and the worst relative difference."""
    rel = [(abs(float(r.computed) / r.published - 1.0), label, r.name) for label, r in values if not r.failed]
    worst = max(rel, default=(float("nan"), "", ""))
    counts = [len(values)] + [sum(x <= b for x, _, _ in rel) for b in (1e-3, 1e-2, 5e-2)] + [len(values) - len(rel)]
    return counts + [f"{100 * worst[0]:.2f} % ({worst[1]}: {worst[2]})"], worst[0]


def _inertia_summary(tables, quick):
    """The summary's first statement: the fitted Theta_p against the seed's stated one, on the same tables."""
    fitted, stated, ratio = disk_inertia()
    mine = _table_values(tables)
    theirs = _table_values([_table_2(stated), _table_c(quick, stated), _table_twisted(stated)])
    (a, wa), (b, wb) = _band_counts(mine), _band_counts(theirs)
    reprints = sum(r.kind == "derived" for _, r in mine)
    text = (f"Fitted parameter. Every disk of the seed's laboratory models (models 1-10, the twisted shaft, the "
            f"rotors on flexible bearings) has Theta_p = {sci(fitted)} kg m^2 (Theta_a = Theta_p/{ratio:.3g}): "
            f"a value fitted to Tables 2.2-2.4 and C.1-C.3, the very tables it is judged against below. The "
            f"seed states a disk of {SEED_DISK_MASS:g} kg and radius {SEED_DISK_RADIUS} m, Theta_p = "
            f"{sci(stated)} kg m^2: with it, {b[1]} of the {b[0]} values of Tables 2.2-2.4 and C.1-C.5 ({reprints} "
            f"of them the 3-element twisted rows that reprint model 7) are within 0.1 % (worst {100 * wb:.1f} %), "
            f"against {a[1]} of {a[0]} with the fitted value (worst {100 * wa:.2f} %)."
            + (" (quick: Tables C.1-C.3 at mu_W = 0.3 only.)" if quick else ""))
    header = ["Theta_p [kg m^2]", "table values", "within 0.1 %", "within 1 %", "within 5 %", "not computed",
              "worst"]
    return Summary(text, header, [[f"{sci(fitted)} (fitted)"] + a, [f"{sci(stated)} (seed's disk)"] + b])


def _chart(case, key="sections.flat.anisotropy", overrides=(), n_mu=100, n_speed=800, top=3.0, mu_max=0.99):
    build = case_builder(case, key, list(overrides))
    return stability_chart(build, "mu_W", np.linspace(0.0, mu_max, n_mu), np.linspace(0.0, top, n_speed),
                           normalized=True)


def _grid_figure(charts, titles, ncols=2):
    import matplotlib.pyplot as plt

    n = len(charts)
    nrows = (n + ncols - 1) // ncols
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.2 * ncols, 3.6 * nrows), squeeze=False)
    for ax, ch, title in zip(axes.flat, charts, titles):
        ax.contourf(ch.speeds, ch.values, ch.unstable.astype(float), levels=[0.5, 1.5], colors=["0.55"])
        wn = ch.natural_frequencies / ch.omega1[:, None]
        for j in range(min(wn.shape[1], 6)):
            ax.plot(wn[:, j], ch.values, "--", color="C0", lw=0.8)
        ax.set_xlim(ch.speeds[0], ch.speeds[-1])
        ax.set_title(title, fontsize=10)
        ax.set_xlabel(r"$\Omega/\omega_1$ at $\Omega=0$")
        ax.set_ylabel(r"$\mu_W$")
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.tight_layout()
    return fig


def _single_disk_section(quick):
    n_mu, n_sp = (25, 200) if quick else (100, 800)
    items = [_table_2()]
    charts = [_chart("model3", overrides=[f"elements.1.orientation_deg={db}"], n_mu=n_mu, n_speed=n_sp)
              for db in (0, 30, 45, 60, 90)]
    items.append(Figure("Fig. 2.12", "Stability chart obtained through eigenvalue analysis of the undamped "
                        "anisotropic rotor with single disk at various coefficients of the element anisotropy "
                        "mu_W and the differences delta-beta in the shaft orientation.",
                        _grid_figure(charts, [f"delta-beta = {db} deg" for db in (0, 30, 45, 60, 90)]),
                        "Shaded: unstable; dashed: natural frequencies at rest. At 90 deg the area shrinks "
                        "to the line omega_1 = omega_2 (quasi-round shaft)."))
    ch = _chart("model3", n_mu=n_mu, n_speed=n_sp, top=2.0, mu_max=0.5)
    res = unstable_intervals(load_case("model3"), 0.0, 400.0)
    w1 = res.natural_frequencies[0]
    (a, b), = res.unstable if len(res.unstable) == 1 else [(np.nan, np.nan)]
    why = f"{len(res.unstable)} unstable areas computed, 1 published"
    items.append(Figure("Fig. 2.13", "Stability chart of the undamped anisotropic rotor with single disk and "
                        "delta-beta = 30 deg for various mu_W; at mu_W = 0.3 unstable from 1.0002 to 1.3051 "
                        "omega_1.", plot_chart(ch),
                        f"Computed at mu_W = 0.3: {a / w1:.5f} to {b / w1:.5f} omega_1, "
                        f"omega_2/omega_1 = {res.natural_frequencies[1] / w1:.5f}."))
    items.append(Table("Fig. 2.13 values", "Model 3 at mu_W = 0.3, in units of omega_1 at rest.",
                       [Row("lower boundary / omega_1", 1.0002, a / w1, "", 1e-3, kind="derived", failure=why),
                        Row("upper boundary / omega_1", 1.3051, b / w1, "", 1e-3, kind="derived", failure=why),
                        Row("omega_2 / omega_1", 1.3043, res.natural_frequencies[1] / w1, "", 1e-3,
                            kind="derived")],
                       "The seed's values are the ratios of its Table 2.3 values for model 3 (counted as derived). "
                       + fitted_note()))
    cb = campbell(load_case("model3"), np.linspace(0.0, 2.5 * w1, 200 if quick else 600))
    items.append(Figure("Fig. 2.15", "(a) Non-dimensional Campbell diagram of the undamped anisotropic rotor "
                        "with single disk and (b) decay rate plot.", plot_campbell(cb, max_ratio=2.5)))
    charts = [_chart(f"model{m}", n_mu=n_mu, n_speed=n_sp, top=2.0) for m in (1, 2, 3, 4)]
    items.append(Figure("Fig. 2.16", "Comparison of stability charts of undamped anisotropic rotor cases with "
                        "single disk: (a) model 1, (b) model 2, (c) model 3 and (d) model 4; natural "
                        "frequencies at rest dashed.", _grid_figure(charts, [f"model {m}" for m in (1, 2, 3, 4)])))
    return Section("single-disk-rigid", "Single disk on rigid bearings (Sec. 2.10.1)", 20, items, fitted_note())


def _two_disk_section(quick):
    n_mu, n_sp = (20, 200) if quick else (60, 600)
    items = [_table_c(quick)]
    charts = [_chart(f"model{m}", n_mu=n_mu, n_speed=n_sp, top=6.0) for m in range(5, 11)]
    items.append(Figure("Fig. 3.3", "Stability charts of undamped anisotropic rotor cases with two disks and "
                        "three shaft elements: models 5-10; natural frequencies at rest dashed.",
                        _grid_figure(charts, [f"model {m}" for m in range(5, 11)])))
    for label, model in (("Fig. 3.4", 5), ("Fig. 3.5", 7)):
        rotor = load_case(f"model{model}")
        w1 = natural_frequencies(rotor)[0]
        cb = campbell(rotor, np.linspace(0.0, 6.0 * w1, 300 if quick else 900))
        items.append(Figure(label, f"(a) Non-dimensional Campbell diagram of the undamped two-disk rotor, "
                            f"model {model}, mu_W = 0.3, and (b) decay rate plot.", plot_campbell(cb, max_ratio=6)))
    items.append(Table("Sec. 3.4.2 readings", "Unstable areas read off Figs. 3.4-3.5 (two decimals), in omega_1.",
                       _campbell_readings(), "The seed's readings are its Table C.2 values for models 5 and 7 "
                       "divided by omega_1, to two decimals (counted as derived)."))
    items.append(_table_twisted())
    charts = [_chart(f"twisted{n}", n_mu=n_mu, n_speed=n_sp, top=6.0) for n in (6, 24)]
    items.append(Figure("Fig. 3.6", "Stability charts of the undamped twisted anisotropic shaft with two disks "
                        "(delta-beta = 60 deg): (a) 6 elements, (b) 24 elements.",
                        _grid_figure(charts, ["6 elements", "24 elements"])))
    items.append(Figure("Figs. 3.7-3.10", "Boundaries of the three unstable areas and the first four natural "
                        "frequencies of the twisted shaft at mu_W = 0.3 against the number of elements "
                        "(3, 6, 24, and 48 beyond the seed).", _twist_convergence()))
    return Section("two-disk-rigid", "Two disks on rigid bearings, twisted shaft (Sec. 3.4)", 25, items,
                   fitted_note())


def _campbell_readings():
    rows = []
    for model, areas in ((5, [(1.04, 1.41), (4.12, 5.61)]), (7, [(1.04, 1.32), (2.70, 3.05), (4.22, 5.27)])):
        res = unstable_intervals(load_case(f"model{model}"), 0.0, 1200.0)
        w1 = res.natural_frequencies[0]
        got = res.unstable if len(res.unstable) == len(areas) else [(np.nan, np.nan)] * len(areas)
        why = f"{len(res.unstable)} unstable areas computed, {len(areas)} read"
        for k, ((lo, hi), (a, b)) in enumerate(zip(areas, got)):
            rows += [Row(f"model {model}: area {k + 1} lower", lo, a / w1, kind="derived", failure=why),
                     Row(f"model {model}: area {k + 1} upper", hi, b / w1, kind="derived", failure=why)]
    return rows


def _twist_convergence():
    import matplotlib.pyplot as plt

    base = load_case("twisted3")
    sec, disk = base.elements[0].section, base.disks[0]
    ns = [3, 6, 24, 48]
    bounds, freqs = [], []
    for n in ns:
        els = twisted_shaft(0.3, sec, n, 0.0, np.pi / 3)
        disks = [type(disk)(n // 3, disk.mass, disk.polar_inertia, disk.axial_inertia),
                 type(disk)(2 * n // 3, disk.mass, disk.polar_inertia, disk.axial_inertia)]

        r = Rotor(els, disks, [RigidSupport(0), RigidSupport(n)])
        res = unstable_intervals(r, 0.0, 1200.0)
        bounds.append(np.array(res.unstable).ravel())
        freqs.append(res.natural_frequencies[:4])
    bounds, freqs = np.array(bounds), np.array(freqs)
    fig, axes = plt.subplots(1, 4, figsize=(13, 3.2))
    for k in range(3):
        axes[k].plot(ns, bounds[:, 2 * k], "o-", label="lower")
        axes[k].plot(ns, bounds[:, 2 * k + 1], "s-", label="upper")
        axes[k].set_title(f"area {'I' * (k + 1)}")
        axes[k].set_xscale("log")
        axes[k].legend(fontsize=8)
    for j in range(4):
        axes[3].plot(ns, freqs[:, j], "o-", label=rf"$\omega_{j + 1}$")
    axes[3].set_title("natural frequencies")
    axes[3].set_xscale("log")
    axes[3].legend(fontsize=8)
    for ax in axes:
        ax.set_xlabel("elements")
        ax.set_ylabel("rad/s")
    fig.tight_layout()
    return fig


#: Table 4.1: the test rig's natural frequencies (Hz), measured and computed in the seed (massless shaft, D_a 0.18)
RIG_MEASURED_HZ = (21.0, 26.0, 55.0, 68.0)
RIG_SEED_HZ = (25.3, 33.5, 55.7, 72.8)


def main_interval(res):
    """The widest unstable interval of a stability result (rad/s), or None where it has none."""
    return max(res.unstable, key=lambda iv: iv[1] - iv[0], default=None)


def _pairs(name, published, got, unit, why, tolerance=None, kind="seed"):
    """Rows 'name: lower/upper' of a published interval against a computed one (None: not computed)."""
    return [Row(f"{name}: {side}", p, None if got is None else got[j] / HZ, unit, tolerance, kind=kind, failure=why)
            for j, (side, p) in enumerate(zip(("lower", "upper"), published))]


def _table_4_2(res):
    main = main_interval(res)
    und = load_case("test-rig", ["damping.internal_ratio=0.0", "damping.external_ratio=0.0"])
    ures = unstable_intervals(und, 0.0, 600.0)
    rows = (_pairs("unstable (D_a = 0.18)", (57.7, 74.2), main, "Hz", "no unstable speed computed", 0.02)
            + _pairs("measured unstable", (56.0, 71.0), main, "Hz", "no unstable speed computed", kind="measured"))
    areas = [(26.4, 34.8), (42.7, 51.8), (56.3, 75.7)]
    why = f"{len(ures.unstable)} undamped unstable areas computed, {len(areas)} in the seed's Campbell diagram"
    for k, pub in enumerate(areas):
        got = ures.unstable[k] if len(ures.unstable) == len(areas) else None
        rows += _pairs(f"undamped area {k + 1} (seed's Campbell)", pub, got, "Hz", why)
    others = [iv for iv in res.unstable if iv != main]
    growth = [float(res.growth[(res.speeds >= a) & (res.speeds <= b)].max(initial=0.0)) for a, b in others]
    note = ("Also unstable with D_a = 0.18: " + ", ".join(f"{a / HZ:.2f}-{b / HZ:.2f} Hz" for a, b in others)
            + f" (growth at most {max(growth):.2g} 1/s on the speed grid, a combination resonance where the first "
              "two forward whirls meet; its existence depends on the assumed disk inertia).") if others else ""
    return Table("Table 4.2", "Unstable regions of the test rig [Hz].", rows, note)


def _rig_section(quick):
    rotor = load_case("test-rig")
    res = unstable_intervals(rotor, 0.0, 600.0)
    wn = res.natural_frequencies / HZ
    rows = [Row(f"f_{k + 1} (computed in the seed)", p, wn[k], "Hz", 0.05)
            for k, p in enumerate(RIG_SEED_HZ)]
    rows += [Row(f"f_{k + 1} (measured)", p, wn[k], "Hz", kind="measured")
             for k, p in enumerate(RIG_MEASURED_HZ)]
    disk = rotor.disks[0]
    assumed = (f"Assumed parameter (the seed gives no disk inertia): Theta_p = {sci(disk.polar_inertia)} kg m^2, a "
               f"steel disk of the seed's {disk.mass:g} kg and Theta_p/Theta_a = "
               f"{disk.polar_inertia / disk.axial_inertia:.3g}, not fitted to the results.")
    t41 = Table("Table 4.1", "Natural frequencies of the test rig [Hz]: Im(lambda) at rest with D_a = 0.18 "
                "(as the seed reads them), massless shaft.", rows,
                assumed + " The gap to the measurement is the massless shaft's (see 'beyond').")
    t42 = _table_4_2(res)
    cb = campbell(rotor, np.linspace(0.0, 90 * HZ, 300 if quick else 900))
    fig = plot_campbell(cb, max_ratio=4)

    lengths = "/".join(f"{1e3 * e.length:.0f}" for e in rotor.elements)
    angles = "/".join(f"{np.degrees(e.orientation):.0f}" for e in rotor.elements)
    sketch = Figure("Fig. 4.11", f"Modelling of the experimental rotor (anisorotor draw test-rig): elements "
                    f"{lengths} mm at {angles} deg, {len(rotor.bearings)} pinned supports, {len(rotor.disks)} disks.",
                    plot_rotor(rotor))
    return Section("test-rig", "The test rig (chapter 4)", 45, text=assumed, items=
                   [sketch, t41, t42, Figure("Fig. 4.12", "(a) Campbell diagram of the simulated rotor with the modal "
                                     "external damping coefficient D_a = 0.18, (b) decay rate plots of the 16 "
                                     "eigenvalues.", fig)])


def sections(quick: bool):
    single, double, rig = _single_disk_section(quick), _two_disk_section(quick), _rig_section(quick)
    tables = [t for sec in (single, double) for t in sec.items
              if isinstance(t, Table) and t.label in ("Tables 2.2-2.4", "Tables C.1-C.3", "Tables C.4-C.5")]
    single.summary.append(_inertia_summary(tables, quick))
    return [single, double, rig]
