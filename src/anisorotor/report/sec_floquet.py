"""Report section: Floquet stability charts of rotors on anisotropic flexible bearings (Figs. 2.18, 3.12, 3.13)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from anisorotor.analysis.tongues import RESOLUTION
from anisorotor.report.base import Figure, Row, Section, Table, fitted_note
from anisorotor.analysis.floquet import floquet_chart
from anisorotor.cases.files import case_builder, load_case
from anisorotor.plotting.floquet import plot_floquet_chart
from anisorotor.plotting.modal import plot_rotor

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


#: resolution (omega_1) of the figures' rows: a picture of the chart; the merge table scans finer
FIGURE_RESOLUTION = 1e-2
#: resolution (omega_1) of the merge scans of Fig. 2.18 (the gaps near a merge are narrower than 1e-4)
MERGE_RESOLUTION = 1e-5


def _chart(case, top, n_values, n_speeds, accuracy, resolution):
    build = case_builder(case, KEY)
    # the fast modes' multipliers cross often at low speed (combination tongues of high order): refining
    # every such cell of a 16-state chart to 1e-3 costs 20 times the grid, for a figure that cannot show it
    return floquet_chart(build, KEY, np.linspace(0.0, 0.8, n_values), np.linspace(0.3, top, n_speeds),
                         normalized=True, accuracy=accuracy, resolution=resolution)


def _regions(row, x, min_width=0.003):
    """The unstable regions of one chart row as (first, last) speed; narrower than ``min_width``: left out."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], row.astype(int), [0]])))
    return [(x[a], x[b - 1]) for a, b in zip(edges[::2], edges[1::2]) if x[b - 1] - x[a] >= min_width]


@dataclass
class RegionScan:
    """The unstable regions (in Omega/omega_1) of a case at each scanned mu_W."""

    mus: np.ndarray
    regions: list  # per mu_W: [(lo, hi), ...]

    @property
    def counts(self) -> list[int]:
        return [len(r) for r in self.regions]

    @property
    def last3(self) -> float:
        """The largest scanned mu_W with three (or more) separate regions (NaN: none)."""
        return max((m for m, c in zip(self.mus, self.counts) if c >= 3), default=float("nan"))

    @property
    def first1(self) -> float:
        """The smallest scanned mu_W above :attr:`last3` with a single region (NaN: none)."""
        return min((m for m, c in zip(self.mus, self.counts) if c == 1 and m > self.last3), default=float("nan"))

    def first_join(self) -> tuple[float, str]:
        """(mu_W, "upper" or "lower"): the first scanned mu_W after the last one with exactly three regions
        that has two, and which neighbouring pair joined; (NaN, "") where the scan does not show it.
        """
        three = [k for k, c in enumerate(self.counts) if c == 3]
        two = [k for k, c in enumerate(self.counts) if c == 2 and three and k > three[-1]]
        if not two:
            return float("nan"), ""
        (_, b1), (a2, b2), (a3, _) = self.regions[three[-1]]
        (_, hi), (lo, _) = self.regions[two[0]]
        gap = 0.5 * (hi + lo)  # the gap left: near the lower one (b1..a2) means the upper two joined
        which = "upper" if abs(gap - 0.5 * (b1 + a2)) < abs(gap - 0.5 * (b2 + a3)) else "lower"
        return float(self.mus[two[0]]), which


def region_scan(case, mus, lo=0.9, hi=1.6, n=701, min_width=0.003, resolution=RESOLUTION) -> RegionScan:
    """The unstable regions of ``case`` at each mu_W of ``mus``, in Omega/omega_1 in [lo, hi] on ``n`` speeds
    refined where the multiplier structure changes (:mod:`anisorotor.analysis.tongues`) to ``resolution`` (omega_1);
    regions narrower than ``min_width`` (tongues) are not counted.
    """
    from anisorotor.analysis.floquet import floquet_chart
    from anisorotor.cases.files import case_builder

    x = np.linspace(lo, hi, n)
    ch = floquet_chart(case_builder(case, KEY), KEY, mus, x, normalized=True, resolution=resolution)
    # the rows' intervals from their scans refined where the multipliers change structure (no gap missed)
    return RegionScan(np.asarray(mus, float), [[(float(a), float(b)) for a, b in row if b - a >= min_width]
                                               for row in ch.intervals])


def _nan_why(value, why):
    return why if not np.isfinite(value) else ""


def _centre_rows(quick):
    """Region centres at small shaft anisotropy against omega_1, the mean and omega_2 at rest;
    and the largest relative offset.
    """
    from anisorotor.analysis.floquet import floquet_chart
    from anisorotor.cases.files import case_builder

    rows, offsets = [], []
    for case, mu_l in (("flexible3-mu03", 0.3), ("flexible3-mu06", 0.6)):
        x = np.linspace(0.9, 1.7, 241 if quick else 1601)
        ch = floquet_chart(case_builder(case, KEY), KEY, [0.03], x, normalized=True)
        centres = [0.5 * (a + b) for a, b in _regions(ch.unstable[0], x, 0.0)]
        w2 = ch.natural_frequencies[0, 1] / ch.omega1[0]
        why = f"{len(centres)} regions at mu_W = 0.03, three expected"
        for name, pred, k in (("omega_1", 1.0, 0), ("(omega_1+omega_2)/2", 0.5 * (1 + w2), 1), ("omega_2", w2, 2)):
            got = centres[k] if len(centres) == 3 else None
            rows.append(Row(f"mu_L = {mu_l}, mu_W = 0.03: region {k + 1} centre / omega_1 (at {name} = "
                            f"{pred:.4f})", None, got, "Omega/omega_1", failure=why))
            if got is not None:
                offsets.append(abs(got / pred - 1.0))
    return rows, max(offsets, default=float("nan"))


def _structure_table(quick):
    """Figs. 2.18 and 3.12: where the three unstable regions merge, scanned beyond the seed's chart."""
    # the gaps between the regions close continuously as mu_W grows, so where they merge depends on the
    # narrowest gap resolved: refined to 1e-5 omega_1 the merges come out as at 1e-6; at 1e-4 mu_L 0.3's did
    # not, nor on the plain grid of 1401 speeds taken before (gaps of 4e-5 to 4e-4 missed; docs/floquet.md)
    step, n, reso = (0.04, 201, RESOLUTION) if quick else (0.005, 201, MERGE_RESOLUTION)
    a = region_scan("flexible3-mu03", np.round(np.arange(0.26, 0.42 + 1e-9, step), 4), 0.9, 1.3, n, resolution=reso)
    b = region_scan("flexible3-mu06", np.round(np.arange(0.50, 0.64 + 1e-9, step), 4), 0.85, 1.6, n,
                    resolution=reso)
    none3, none1 = "no scanned mu_W has three separate regions", "no scanned mu_W above them has a single region"
    rows = []
    for mu_l, scan, pub in ((0.3, a, 0.32), (0.6, b, 0.56)):
        join, which = scan.first_join()
        rows += [Row(f"mu_L = {mu_l}: largest mu_W with three separate regions", pub, scan.last3, "",
                     failure=_nan_why(scan.last3, none3)),
                 Row(f"mu_L = {mu_l}: smallest mu_W with a single region", pub, scan.first1, "", kind="repeat",
                     failure=_nan_why(scan.first1, none1)),
                 Row(f"mu_L = {mu_l}: first mu_W with two regions (the {which or '?'} two joined)", None, join, "",
                     failure=_nan_why(join, "no scanned mu_W has two regions after three"))]
    # Fig. 3.12 (model 5 on the bearings): the first unstable area splits in three below 0.64 (mu_L 0.3) and
    # up to the chart's top, 0.8 (mu_L 0.6): that one is a bound, and the scan goes beyond it
    step5, n5 = (0.04, 161) if quick else (0.01, 481)
    c = region_scan("flexible5-mu03", np.round(np.arange(0.56, 0.72 + 1e-9, step5), 4), 0.85, 1.65, n5, 0.03)
    d = region_scan("flexible5-mu06", np.round(np.arange(0.72 if quick else 0.74, 0.90 + 1e-9, step5), 4), 0.85,
                    1.65, n5, 0.03)
    rows += [Row("model 5, mu_L = 0.3: largest mu_W with three separate regions in area I (seed: below 0.64)",
                 0.64, c.last3, "", failure=_nan_why(c.last3, none3)),
             Row("model 5, mu_L = 0.3: smallest mu_W with one region in area I", 0.64, c.first1, "", kind="repeat",
                 failure=_nan_why(c.first1, none1)),
             Row("model 5, mu_L = 0.6: largest mu_W with three separate regions in area I (seed: three regions "
                 "up to its chart's top, 0.8)", 0.8, d.last3, "", bound=">=", failure=_nan_why(d.last3, none3)),
             Row("model 5, mu_L = 0.6: smallest mu_W with one region in area I (beyond the seed's chart)", None,
                 d.first1, "", failure=_nan_why(d.first1, none1))]
    centres, offset = _centre_rows(quick)
    join, which = a.first_join()
    note = (f"Merges found by scanning mu_W in steps of {step:g} on {n} speeds, refined where the multipliers "
            f"change structure to {reso:g} omega_1 (model 5: steps of {step5:g} on {n5} speeds refined to "
            f"{RESOLUTION:g} omega_1, for mu_L = 0.6 to mu_W = {d.mus[-1]:g}, beyond the seed's chart; gaps "
            "narrower than that can be missed, docs/floquet.md gives finer values); the published values "
            "are read from the seed's text on Figs. 2.18 and 3.12, and each is compared with the last mu_W with three "
            "regions and the first with one (the second row counted as a repeat). The seed's mu_L = 0.6 value for "
            "model 5 is its chart's top: a lower bound. "
            f"For mu_L = 0.3 the {which or '?'} two regions join first (mu_W = {join:.3f}) and the last two at "
            f"{a.first1:.3f}; the seed's 0.32 lies {abs(a.first1 - 0.32):.3f} "
            f"{'below' if a.first1 > 0.32 else 'above'} the latter. At small mu_W the region centres lie within "
            f"{100 * offset:.1f} % of omega_1, the mean and omega_2 at rest; the remaining offset is the gyroscopic "
            "shift of the frequencies at speed. " + fitted_note())
    return Table("Figs. 2.18 and 3.12 structure", "Where the three unstable regions of Figs. 2.18 and 3.12 merge, "
                 "and where they sit at small shaft anisotropy", rows + centres, note=note)


def sections(quick: bool) -> list[Section]:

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
        # quick: the grid alone (its spacing as resolution: nothing refined)
        reso = 1.01 * (top - 0.3) / (ns - 1) if quick else FIGURE_RESOLUTION
        ch = _chart(case, top, nv, ns, acc, reso)
        fig = plot_floquet_chart(ch, label=r"anisotropy $\mu_W$", title=f"{label}: {case}")
        import matplotlib.pyplot as plt

        plt.close(fig)
        items.append(Figure(label, caption, fig,
                            note=f"Computed: {nv} x {ns} points (mu_W x Omega/omega_1), Floquet multipliers "
                                 f"from Magnus-4 monodromy matrices, unstable where rho > 1 + 1e-6, each row refined "
                                 f"where the multipliers change structure to {reso:.2g} omega_1; omega_1, "
                                 f"omega_2 at Omega = 0 and t = 0. Reproduce: anisorotor chart {case} --vary "
                                 f"{KEY}=0:0.8:81 --from 0.3 --to {top:g} --normalized --steps 271 --plot f.png "
                                 "--out f.nc"))
    items.append(_structure_table(quick))
    c03, c06 = load_case("flexible3-mu03").bearings[0], load_case("flexible3-mu06").bearings[0]
    text = (f"Rotors on massless undamped anisotropic bearings (c_z = {c03.stiffness_z:.0f} N/m, c_y = "
            f"{c03.stiffness_y:.0f} or {c06.stiffness_y:.0f} N/m) are "
            "time-periodic with T = pi/Omega in both frames; the bearings are condensed statically at every phase "
            "(Eqs. 2.116-2.120) and the monodromy matrix Psi(T) (Eq. 2.138) is integrated by a fourth-order Magnus "
            "method on a phase grid shared by all speeds. The charts reproduce the seed's shapes: for the single "
            "disk three separate regions at omega_1, (omega_1+omega_2)/2 and omega_2 at low mu_W which merge into "
            "one above a mu_W that grows with mu_L. Narrow tongues at higher speed appear as isolated points, as "
            "the seed notes (\"narrow instability tongues between Omega/omega = 2 and 3 cannot be resolved\")."
            + " " + fitted_note())
    return [Section("floquet-flexible-bearings", "Floquet stability on anisotropic flexible bearings", 30, items, text)]
