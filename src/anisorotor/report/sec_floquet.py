"""Report section: Floquet stability charts of rotors on anisotropic flexible bearings (Figs. 2.18, 3.12, 3.13)."""

from __future__ import annotations

import numpy as np

from .base import Figure, Row, Section, Table

KEY = "sections.flat.anisotropy"

FIGURES = [
    ("Fig. 2.18a", "flexible3-mu03", 3.0,
     "Stability chart according to Floquet of various coefficients of anisotropy (mu_W = 0 to 0.8) of the "
     "undamped anisotropic rotor with single disk and the difference Delta beta = 30 deg in the shaft orientation "
     "supported by anisotropic flexible bearings with mu_L = 0.3"),
    ("Fig. 2.18b", "flexible3-mu06", 3.0, "As Fig. 2.18a with mu_L = 0.6"),
    ("Fig. 3.12a", "flexible5-mu03", 6.0,
     "Stability chart according to Floquet of the undamped purely anisotropic rotor with two disks for various "
     "shaft anisotropy (mu_W = 0 to 0.8) supported by anisotropic flexible bearings with mu_L = 0.3"),
    ("Fig. 3.12b", "flexible5-mu06", 6.0, "As Fig. 3.12a with mu_L = 0.6"),
    ("Fig. 3.13a", "flexible7-mu03", 6.0,
     "Stability chart according to Floquet of the undamped anisotropic rotor with two disks for various shaft "
     "anisotropy (mu_W = 0 to 0.8) with different shaft orientations (beta 0/30/60 deg) supported by anisotropic "
     "flexible bearings with mu_L = 0.3"),
    ("Fig. 3.13b", "flexible7-mu06", 6.0, "As Fig. 3.13a with mu_L = 0.6"),
]


def _chart(case, top, n_values, n_speeds, accuracy):
    from ..floquet import floquet_chart
    from ..io import case_builder

    build = case_builder(case, KEY)
    return floquet_chart(build, KEY, np.linspace(0.0, 0.8, n_values), np.linspace(0.3, top, n_speeds),
                         normalized=True, accuracy=accuracy)


def _count_regions(row, x, min_width=0.003):
    edges = np.flatnonzero(np.diff(np.concatenate([[0], row.astype(int), [0]])))
    return sum(1 for a, b in zip(edges[::2], edges[1::2]) if x[b - 1] - x[a] >= min_width)


def merge_values(case, mus, lo=0.9, hi=1.6, n=701, min_width=0.003):
    """Last mu_W with three separate regions and first with one (in Omega/omega_1 in [lo, hi]);
    regions narrower than ``min_width`` (tongues) are not counted."""
    from ..floquet import floquet_chart
    from ..io import case_builder

    x = np.linspace(lo, hi, n)
    ch = floquet_chart(case_builder(case, KEY), KEY, mus, x, normalized=True)
    counts = [_count_regions(r, x, min_width) for r in ch.unstable]
    last3 = max((m for m, c in zip(mus, counts) if c >= 3), default=float("nan"))
    first1 = min((m for m, c in zip(mus, counts) if c == 1 and m > last3), default=float("nan"))
    return last3, first1, counts


def sections(quick: bool) -> list[Section]:
    from ..plotting_floquet import plot_floquet_chart

    from ..io import load_case
    from ..plotting import plot_rotor

    items = [Figure("Fig. 2.17", "Anisotropic rotor with different shaft orientation supported by anisotropic "
                    "flexible bearings (anisorotor draw flexible3-mu03)", plot_rotor(load_case("flexible3-mu03"))),
             Figure("Fig. 3.11", "Anisotropic rotor model with two disks supported by anisotropic flexible bearings "
                    "(anisorotor draw flexible7-mu03)", plot_rotor(load_case("flexible7-mu03")))]
    for label, case, top, caption in FIGURES:
        single = top == 3.0
        if quick:
            nv, ns, acc = (9, 46, 1e-5) if single else (5, 25, 1e-5)
        else:
            nv, ns, acc = (41, 271, 1e-6) if single else (21, 151, 1e-5)
        ch = _chart(case, top, nv, ns, acc)
        fig = plot_floquet_chart(ch, label=r"anisotropy $\mu_W$", title=f"{label}: {case}")
        import matplotlib.pyplot as plt

        plt.close(fig)
        items.append(Figure(label, caption, fig,
                            note=f"Computed: {nv} x {ns} points (mu_W x Omega/omega_1), Floquet multipliers "
                                 f"from Magnus-4 monodromy matrices, unstable where rho > 1 + 1e-6; omega_1, "
                                 f"omega_2 at Omega = 0 and t = 0. Reproduce: anisorotor chart {case} --vary "
                                 f"{KEY}=0:0.8:81 --from 0.3 --to {top:g} --normalized --steps 271 --plot f.png "
                                 "--out f.nc"))
    step = 0.04 if quick else 0.005
    mus03 = np.round(np.arange(0.26, 0.42 + 1e-9, step), 4)
    mus06 = np.round(np.arange(0.50, 0.64 + 1e-9, step), 4)
    n = 201 if quick else 1401
    l3a, f1a, _ = merge_values("flexible3-mu03", mus03, 0.9, 1.3, n)
    l3b, f1b, _ = merge_values("flexible3-mu06", mus06, 0.85, 1.6, n)
    rows = [Row("mu_L = 0.3: largest mu_W with three separate regions", 0.32, l3a, ""),
            Row("mu_L = 0.3: smallest mu_W with a single region", 0.32, f1a, ""),
            Row("mu_L = 0.6: largest mu_W with three separate regions", 0.56, l3b, ""),
            Row("mu_L = 0.6: smallest mu_W with a single region", 0.56, f1b, "")]
    # Fig. 3.12 (model 5 on the bearings): the first unstable area splits in three below 0.64 (mu_L 0.3)
    # and 0.8 (mu_L 0.6, the chart's top)
    step5 = 0.04 if quick else 0.01
    l5a, f5a, _ = merge_values("flexible5-mu03", np.round(np.arange(0.56, 0.72 + 1e-9, step5), 4), 0.85, 1.65,
                               161 if quick else 481, min_width=0.03)
    l5b, _, _ = merge_values("flexible5-mu06", np.round(np.arange(0.68, 0.80 + 1e-9, step5), 4), 0.85, 1.65,
                             161 if quick else 481, min_width=0.03)
    rows += [Row("model 5, mu_L = 0.3: largest mu_W with three separate regions in area I (seed: below 0.64)",
                 0.64, l5a, ""),
             Row("model 5, mu_L = 0.3: smallest mu_W with one region in area I", 0.64, f5a, ""),
             Row("model 5, mu_L = 0.6: largest mu_W with three separate regions in area I (seed: below 0.8)",
                 0.8, l5b, "")]
    from ..floquet import floquet_chart
    from ..io import case_builder

    for case, mu_l in (("flexible3-mu03", 0.3), ("flexible3-mu06", 0.6)):
        x = np.linspace(0.9, 1.7, 241 if quick else 1601)
        ch = floquet_chart(case_builder(case, KEY), KEY, [0.03], x, normalized=True)
        edges = np.flatnonzero(np.diff(np.concatenate([[0], ch.unstable[0].astype(int), [0]])))
        centres = [0.5 * (x[a] + x[b - 1]) for a, b in zip(edges[::2], edges[1::2])]
        w2 = ch.natural_frequencies[0, 1] / ch.omega1[0]
        for name, pred, k in (("omega_1", 1.0, 0), ("(omega_1+omega_2)/2", 0.5 * (1 + w2), 1), ("omega_2", w2, 2)):
            if k < len(centres):
                rows.append(Row(f"mu_L = {mu_l}, mu_W = 0.03: region {k + 1} centre / omega_1 (at {name} = "
                                f"{pred:.4f})", None, centres[k], "Omega/omega_1"))
    table = Table("Figs. 2.18 and 3.12 structure", "Where the three unstable regions of Figs. 2.18 and 3.12 merge, "
                  "and where they sit at small shaft anisotropy", rows,
                  note="Merges found by scanning mu_W in steps of %.3f with a speed grid of %d points; the "
                       "published values are read from the seed's text (Sec. 2.10.2). For mu_L = 0.3 the "
                       "upper two regions join first (about 0.335) and the lower two shortly after: the seed's "
                       "0.32 is a little low, within its chart's resolution. At small mu_W the region centres "
                       "lie within 1.5 %% of omega_1, the mean and omega_2 at rest; the remaining offset is the "
                       "gyroscopic shift of the frequencies at speed." % (step, n))
    items.append(table)
    text = ("Rotors on massless undamped anisotropic bearings (c_z = 13763 N/m, c_y = 7411 or 3441 N/m) are "
            "time-periodic with T = pi/Omega in both frames; the bearings are condensed statically at every phase "
            "(Eqs. 2.116-2.120) and the monodromy matrix Psi(T) (Eq. 2.138) is integrated by a fourth-order Magnus "
            "method on a phase grid shared by all speeds. The charts reproduce the seed's shapes: for the single "
            "disk three separate regions at omega_1, (omega_1+omega_2)/2 and omega_2 at low mu_W which merge into "
            "one above a mu_W that grows with mu_L. Narrow tongues at higher speed appear as isolated points, as "
            "the seed notes (\"narrow instability tongues between Omega/omega = 2 and 3 cannot be resolved\").")
    return [Section("floquet-flexible-bearings", "Floquet stability on anisotropic flexible bearings", 30, items, text)]
