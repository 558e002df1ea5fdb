"""Report sections of the rigid-bearing rotor: Tables 2.2-2.4, C.1-C.5, 4.1-4.2; Figs. 2.12-2.16, 3.3-3.10, 4.12."""

from __future__ import annotations

import numpy as np

from ..data import reference_rows
from ..io import case_builder, load_case
from ..modal import campbell
from ..modal import natural_frequencies
from ..plotting import _plt, plot_campbell, plot_chart
from ..stability import stability_chart, unstable_intervals
from .base import Figure, Row, Section, Table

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


def _mu(case, mu):
    return load_case(case, [f"sections.flat.anisotropy={mu}"])


def _table_2():
    rows = []
    for model, mu, w1, w2, lo, hi in TABLE_2:
        res = unstable_intervals(_mu(f"model{model}", mu), 0.0, 400.0)
        a, b = res.unstable[0]
        tag = f"model {model}, mu_W {mu}"
        rows += [Row(f"{tag}: omega_1", w1, res.natural_frequencies[0], "rad/s", 1e-3),
                 Row(f"{tag}: omega_2", w2, res.natural_frequencies[1], "rad/s", 1e-3),
                 Row(f"{tag}: lower boundary", lo, a, "rad/s", 1e-3),
                 Row(f"{tag}: upper boundary", hi, b, "rad/s", 1e-3)]
    return Table("Tables 2.2-2.4", "Natural frequencies and unstable-area boundaries of the single-disk models "
                 "1-4 at mu_W = 0.2, 0.3, 0.5 (rigid bearings, undamped).", rows,
                 "Theta_p = 2.028e-3 kg m^2 with Theta_p/Theta_a = 1.98 (see the case files).")


def _two_disk_rows(case, tag, published):
    (ws, areas) = published
    res = unstable_intervals(case, 0.0, 1200.0)
    rows = [Row(f"{tag}: omega_{k + 1}", w, res.natural_frequencies[k], "rad/s", 1e-3) for k, w in enumerate(ws)]
    got = list(res.unstable)
    named = [(k, a) for k, a in enumerate(areas) if a is not None]
    if len(got) == len(named):
        for (k, (lo, hi)), (a, b) in zip(named, got):
            rows += [Row(f"{tag}: area {'I' * (k + 1)} lower", lo, a, "rad/s", 1e-3),
                     Row(f"{tag}: area {'I' * (k + 1)} upper", hi, b, "rad/s", 1e-3)]
    rows.append(Row(f"{tag}: number of unstable areas", len(named), len(got), "", 0.0))
    return rows


def _table_c(quick):
    rows = []
    for model, by_mu in TABLE_C.items():
        for mu, pub in by_mu.items():
            if quick and mu != 0.3:
                continue
            rows += _two_disk_rows(_mu(f"model{model}", mu), f"model {model}, mu_W {mu}", pub)
    return Table("Tables C.1-C.3", "Two disks, three shaft elements (models 5-10): natural frequencies and the "
                 "boundaries of unstable areas I-III" + (" (quick: mu_W = 0.3 only)." if quick else "."), rows)


def _table_twisted():
    rows = []
    for n, by_mu in TWISTED.items():
        for mu, pub in by_mu.items():
            rows += _two_disk_rows(_mu(f"twisted{n}", mu), f"{n} elements, mu_W {mu}", pub)
    return Table("Tables C.4-C.5", "The twisted shaft (0..60 deg) with 3, 6 and 24 elements.", rows,
                 "Orientations run linearly from 0 on the first element to 60 deg on the last "
                 "(the 3-element rows equal model 7's).")


def _chart(case, key="sections.flat.anisotropy", overrides=(), n_mu=100, n_speed=800, top=3.0, mu_max=0.99):
    build = case_builder(case, key, list(overrides))
    return stability_chart(build, "mu_W", np.linspace(0.0, mu_max, n_mu), np.linspace(0.0, top, n_speed),
                           normalized=True)


def _grid_figure(charts, titles, ncols=2):
    plt = _plt()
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
    (a, b), = res.unstable
    items.append(Figure("Fig. 2.13", "Stability chart of the undamped anisotropic rotor with single disk and "
                        "delta-beta = 30 deg for various mu_W; at mu_W = 0.3 unstable from 1.0002 to 1.3051 "
                        "omega_1.", plot_chart(ch),
                        f"Computed at mu_W = 0.3: {a / w1:.5f} to {b / w1:.5f} omega_1, "
                        f"omega_2/omega_1 = {res.natural_frequencies[1] / w1:.5f}."))
    items.append(Table("Fig. 2.13 values", "Model 3 at mu_W = 0.3, in units of omega_1 at rest.",
                       [Row("lower boundary / omega_1", 1.0002, a / w1, "", 1e-3),
                        Row("upper boundary / omega_1", 1.3051, b / w1, "", 1e-3),
                        Row("omega_2 / omega_1", 1.3043, res.natural_frequencies[1] / w1, "", 1e-3)]))
    cb = campbell(load_case("model3"), np.linspace(0.0, 2.5 * w1, 200 if quick else 600))
    items.append(Figure("Fig. 2.15", "(a) Non-dimensional Campbell diagram of the undamped anisotropic rotor "
                        "with single disk and (b) decay rate plot.", plot_campbell(cb, max_ratio=2.5)))
    charts = [_chart(f"model{m}", n_mu=n_mu, n_speed=n_sp, top=2.0) for m in (1, 2, 3, 4)]
    items.append(Figure("Fig. 2.16", "Comparison of stability charts of undamped anisotropic rotor cases with "
                        "single disk: (a) model 1, (b) model 2, (c) model 3 and (d) model 4; natural "
                        "frequencies at rest dashed.", _grid_figure(charts, [f"model {m}" for m in (1, 2, 3, 4)])))
    return Section("single-disk-rigid", "Single disk on rigid bearings (Sec. 2.10.1)", 20, items)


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
                       _campbell_readings()))
    items.append(_table_twisted())
    charts = [_chart(f"twisted{n}", n_mu=n_mu, n_speed=n_sp, top=6.0) for n in (6, 24)]
    items.append(Figure("Fig. 3.6", "Stability charts of the undamped twisted anisotropic shaft with two disks "
                        "(delta-beta = 60 deg): (a) 6 elements, (b) 24 elements.",
                        _grid_figure(charts, ["6 elements", "24 elements"])))
    items.append(Figure("Figs. 3.7-3.10", "Boundaries of the three unstable areas and the first four natural "
                        "frequencies of the twisted shaft at mu_W = 0.3 against the number of elements "
                        "(3, 6, 24, and 48 beyond the seed).", _twist_convergence()))
    return Section("two-disk-rigid", "Two disks on rigid bearings, twisted shaft (Sec. 3.4)", 25, items)


def _campbell_readings():
    rows = []
    for model, areas in ((5, [(1.04, 1.41), (4.12, 5.61)]), (7, [(1.04, 1.32), (2.70, 3.05), (4.22, 5.27)])):
        res = unstable_intervals(load_case(f"model{model}"), 0.0, 1200.0)
        w1 = res.natural_frequencies[0]
        for k, ((lo, hi), (a, b)) in enumerate(zip(areas, res.unstable)):
            rows += [Row(f"model {model}: area {k + 1} lower", lo, a / w1), Row(f"model {model}: area {k + 1} upper",
                                                                            hi, b / w1)]
    return rows


def _twist_convergence():
    from ..elements import twisted_shaft
    from ..rotor import Rotor

    plt = _plt()
    base = load_case("twisted3")
    sec, disk = base.elements[0].section, base.disks[0]
    ns = [3, 6, 24, 48]
    bounds, freqs = [], []
    for n in ns:
        els = twisted_shaft(0.3, sec, n, 0.0, np.pi / 3)
        disks = [type(disk)(n // 3, disk.mass, disk.polar_inertia, disk.axial_inertia),
                 type(disk)(2 * n // 3, disk.mass, disk.polar_inertia, disk.axial_inertia)]
        from ..elements import RigidSupport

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


def _rig_section(quick):
    rotor = load_case("test-rig")
    res = unstable_intervals(rotor, 0.0, 600.0)
    wn = res.natural_frequencies / HZ
    rows = [Row(f"f_{k + 1} (computed in the seed)", p, wn[k], "Hz", 0.05)
            for k, p in enumerate((25.3, 33.5, 55.7, 72.8))]
    rows += [Row(f"f_{k + 1} (measured)", p, wn[k], "Hz") for k, p in enumerate((21.0, 26.0, 55.0, 68.0))]
    t41 = Table("Table 4.1", "Natural frequencies of the test rig [Hz]: Im(lambda) at rest with D_a = 0.18 "
                "(as the seed reads them), massless shaft.", rows,
                "Disk inertia not given in the seed: Theta_p = 1.38e-3 kg m^2 (steel disk of 1.153 kg with "
                "Theta_p/Theta_a = 1.90). The gap to the measurement is the massless shaft's (see 'beyond').")
    main = max(res.unstable, key=lambda iv: iv[1] - iv[0])
    und = load_case("test-rig", ["damping.internal_ratio=0.0", "damping.external_ratio=0.0"])
    ures = unstable_intervals(und, 0.0, 600.0)
    rows = [Row("unstable (D_a = 0.18): lower", 57.7, main[0] / HZ, "Hz", 0.02),
            Row("unstable (D_a = 0.18): upper", 74.2, main[1] / HZ, "Hz", 0.02),
            Row("measured unstable: lower", 56.0, main[0] / HZ, "Hz"),
            Row("measured unstable: upper", 71.0, main[1] / HZ, "Hz")]
    for k, (lo, hi) in enumerate([(26.4, 34.8), (42.7, 51.8), (56.3, 75.7)]):
        if k < len(ures.unstable):
            rows += [Row(f"undamped area {k + 1}: lower (seed's Campbell)", lo, ures.unstable[k][0] / HZ, "Hz"),
                     Row(f"undamped area {k + 1}: upper (seed's Campbell)", hi, ures.unstable[k][1] / HZ, "Hz")]
    others = [iv for iv in res.unstable if iv != main]
    note = ("Also unstable with D_a = 0.18: " + ", ".join(f"{a / HZ:.2f}-{b / HZ:.2f} Hz" for a, b in others)
            + " (growth below 0.1 1/s, a combination resonance where the first two forward whirls meet; "
              "its existence depends on the unknown disk inertia).") if others else ""
    t42 = Table("Table 4.2", "Unstable regions of the test rig [Hz].", rows, note)
    cb = campbell(rotor, np.linspace(0.0, 90 * HZ, 300 if quick else 900))
    fig = plot_campbell(cb, max_ratio=4)
    from ..plotting import plot_rotor

    sketch = Figure("Fig. 4.11", "Modelling of the experimental rotor (anisorotor draw test-rig): elements "
                    "50/130/180/130/50 mm at 0/0/30/60/60 deg, four pinned supports, two disks.", plot_rotor(rotor))
    return Section("test-rig", "The test rig (chapter 4)", 45,
                   [sketch, t41, t42, Figure("Fig. 4.12", "(a) Campbell diagram of the simulated rotor with the modal "
                                     "external damping coefficient D_a = 0.18, (b) decay rate plots of the 16 "
                                     "eigenvalues.", fig)])


def sections(quick: bool):
    return [_single_disk_section(quick), _two_disk_section(quick), _rig_section(quick)]
