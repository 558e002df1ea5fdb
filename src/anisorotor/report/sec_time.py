"""Reproduction report: time responses, spectral maps and run-ups (seed Secs. 2.10-2.11, 4.2).

Figs. 2.14, 2.19, 2.20, 4.13, 4.14, 4.15 and Table 4.3.  ``quick`` uses fewer speeds
and revolutions and starts the rig's run-up at 50 Hz instead of at rest.
"""

from __future__ import annotations

import numpy as np

from anisorotor.cases.files import load_case
from anisorotor.analysis.modal import natural_frequencies
from anisorotor.timedomain.simulate import simulate
from anisorotor.timedomain.spectral import spectral_map
from anisorotor.analysis.eigen_stability import unstable_intervals
from anisorotor.report.base import Figure, Row, Section, Table, fitted_note, sci
from anisorotor.report.sec_rigid import main_interval
from anisorotor.plotting.time_domain import plot_orbit, plot_runs, plot_spectrogram, plot_time_history
from anisorotor.timedomain.spectral import spectrogram

HZ = 2 * np.pi
SEC_2_11 = ["damping.internal_ratio=0.001", "damping.external_ratio=0.02"]
#: the seed's run-up of Sec. 2.11: "a = 0.02 omega_1^2 at Omega = 0 ~ 551 rad/s^2"
ALPHA = 551.0


def _runups(overrides_list):
    """The Sec. 2.11 run-ups of model 1 with each list of overrides, and their peak |z/eps|."""
    rotors = [load_case("model1", SEC_2_11 + ov) for ov in overrides_list]
    runs = [simulate(rotor, accel=ALPHA, duration=0.6, limit=1.0) for rotor in rotors]
    return runs, [float(np.nanmax(np.abs(r.z[0, :, 0]))) / rotor.disks[0].eccentricity
                  for r, rotor in zip(runs, rotors)]


def _table_4_3(p1, p2):
    """Table 4.3: the first 2 Omega peak below 20 Hz and the first between 25 and 40 Hz (disk 2)."""
    rows = []
    for k, (peaks, seed, measured) in enumerate(((p1, 14.6, 15.0), (p2, 30.8, 30.0))):
        name = ("first", "second")[k]
        got = float(peaks[0]) if len(peaks) else None
        why = "no 2 Omega peak in the speed range"
        rows += [Row(f"{name} 2 Omega peak (disk 2)", seed, got, "Hz", 0.05, failure=why),
                 Row(f"{name} 2 Omega peak (disk 2), measured", measured, got, "Hz", kind="measured", failure=why)]
    return Table("Table 4.3", "Peaks of the 2 Omega component, numerical and measured (seed) against recomputed",
                 rows)


def _rig_in_contact(start: float) -> list:
    """Figs. 4.9-4.10 as measured: the run-up through the unstable band in the safety bearings (test-rig-contact),
    its spectrogram, and the measured contact and broadband speeds (Sec. 4.1) beside the simulated ones.
    """
    rig = load_case("test-rig-contact")
    run = simulate(rig, accel=4.71, start_speed=start, stop_speed=90 * HZ)
    spans = run.contacts[0]
    contact = ((min(c.start_speed for c in spans) / HZ, max(c.end_speed for c in spans) / HZ) if spans
               else (None, None))
    sg = spectrogram(run, disk=0, fmax=400.0)
    wide = sg.speeds[sg.broadband() > 0.5] / HZ  # windows with most of the response off the speed's harmonics
    band = (float(wide.min()), float(wide.max())) if wide.size else (None, None)
    c = rig.contacts[0]
    params = (f"contact stiffness {c.stiffness:.3g} N/m, damping {c.damping:g} N s/m, friction {c.friction:g} on "
              f"the rim (radius {c.radius:g} m), clearance {c.clearance * 1e3:g} mm: chosen, not fitted "
              "(the case's reference says why; docs/contacts.md shows the sensitivity)")
    why = "the run did not touch"
    rows = [Row("first contact (either disk)", 53.0, contact[0], "Hz", kind="measured", failure=why),
            Row("last contact (either disk)", 70.0, contact[1], "Hz", kind="measured", failure=why),
            Row("broadband spectrum from (disk 1)", 60.0, band[0], "Hz", kind="measured", failure="no broadband"),
            Row("broadband spectrum to (disk 1)", 70.0, band[1], "Hz", kind="measured", failure="no broadband")]
    s = run.to_dict()
    return [
        Figure("Fig. 4.9", "Dynamic responses in the time domain of the disks in z-direction, the rotor operated by "
               "constant angular acceleration through its safety bearings (simulated counterpart of the measured "
               "figure; contact shaded)", plot_time_history(run, normalize=False, hz=True),
               note=(f"test-rig-contact, 4.71 rad/s^2 from {start / HZ:.0f} Hz to 90 Hz: {s['status']}; peak radial "
                     "amplitudes " + ", ".join(f"{a * 1e3:.3f}" for a in s["peak_amplitude"]) + " mm; " + params)),
        Figure("Fig. 4.10 (contact)", "Dynamic responses in the spectrogram of disk 1 in z-direction, the run-up "
               "through the safety bearings", plot_spectrogram(sg, fmax=400.0),
               note="broadband: the windows with more than half of the amplitude's RMS away from the speed's first 8 "
                    "harmonics (Spectrogram.broadband)"),
        Table("Sec. 4.1", "The measured run-up through the safety bearings (t = 68-93 s, broadband at t = 80-93 s; "
              "speeds from the text of Sec. 4.1) against the simulated one", rows),
    ]


def sections(quick: bool) -> list[Section]:
    items = []
    # Fig. 2.14: model 3 undamped, spectral map and Omega / 2 Omega components
    m3 = load_case("model3")
    w1 = natural_frequencies(m3)[0]
    sp = np.linspace(0.1, 2.5, 25 if quick else 97) * w1
    smap = spectral_map(m3, sp, revolutions=16 if quick else 32)
    fig_a = smap.plot(hz=False, fmax=None)
    fig_b = smap.plot_components(hz=False)
    p2 = smap.peak_speeds(2, hi=w1) / w1
    area = " and ".join(f"{a / w1:.4f}-{b / w1:.4f}" for a, b in unstable_intervals(m3, 0.0, 2.5 * w1).unstable)
    items.append(Figure("Fig. 2.14a", "Spectral map of the undamped anisotropic rotor with single disk in the "
                        "frequency domain (fixed frame)", fig_a,
                        note=f"model 3, eps = {sci(m3.disks[0].eccentricity, 2)} m, gravity; speeds in the unstable "
                             f"area {area} omega_1 (eigenvalues) diverge and are left out "
                             f"({int(smap.diverged.sum())} of {len(sp)}). {smap.rule}."))
    items.append(Figure("Fig. 2.14b", "Dynamic responses of the undamped anisotropic rotor with single disk in the "
                        "frequency domain: Omega and 2 Omega components", fig_b,
                        note="2 Omega (weight-critical) peak at Omega/omega_1 = "
                             + ", ".join(f"{p:.3f}" for p in p2)))
    # Figs. 2.19, 2.20: run-ups
    mus = (0.0, 0.2, 0.3, 0.5)
    runs, peaks = _runups([[f"sections.flat.anisotropy={mu}"] for mu in mus])
    items.append(Figure("Fig. 2.19", "Dynamic responses of the damped purely anisotropic rotor (D_a = 0.02, "
                        "D_i = 0.001 and delta-beta = 0) with single disk and various anisotropy coefficients mu_W "
                        "of the shaft accelerated through the range of the critical speeds",
                        plot_runs(runs, [f"mu_W = {m}" for m in mus]),
                        note=f"alpha = {ALPHA:g} rad/s^2 from rest; peak |z/eps| = "
                             + ", ".join(f"{p:.1f}" for p in peaks)))
    dbs = (0, 30, 45, 60)
    runs, peaks = _runups([[f"elements.1.orientation_deg={d}"] for d in dbs])
    items.append(Figure("Fig. 2.20", "Dynamic responses of the damped anisotropic rotor with single disk and "
                        "mu_W = 0.3 for various differences delta-beta = 0, 30, 45 and 60 deg in the shaft "
                        "orientations accelerated through the range of the critical speeds",
                        plot_runs(runs, [f"delta-beta = {d} deg" for d in dbs]),
                        note="peak |z/eps| = " + ", ".join(f"{p:.1f}" for p in peaks)))
    # Fig. 4.13 / 4.15 and Table 4.3: the test rig
    rig = load_case("test-rig")
    lo, hi = main_interval(unstable_intervals(rig, 0.0, 600.0)) or (np.nan, np.nan)
    if quick:
        sp = np.concatenate([np.linspace(13.0, 16.5, 8), np.linspace(29.0, 32.5, 8)]) * HZ
    else:
        sp = np.linspace(1.0, 80.0, 159) * HZ
    rmap = spectral_map(rig, sp, revolutions=16 if quick else 24)
    p1 = rmap.peak_speeds(2, 1, hi=20 * HZ) / HZ
    p2 = rmap.peak_speeds(2, 1, lo=25 * HZ, hi=40 * HZ) / HZ
    if not quick:
        items.append(Figure("Fig. 4.13a", "Spectral map of disk 2 (RW2) at constant rotational speed from 1 to 80 Hz "
                            "for rotor with the coefficient of external damping D_a = 0.18",
                            rmap.plot(disk=1, fmax=200.0, normalize=False, log=True),
                            note="log10 of the amplitude (a resonance at the upper edge of the unstable interval, "
                                 f"near {hi / HZ:.0f} Hz, would flatten the rest). " + rmap.rule))
    items.append(Figure("Fig. 4.13b / 4.15", "Dynamic response components (Omega, 2 Omega) of disk 2 in the frequency "
                        "domain", rmap.plot_components(disk=1, normalize=False, marks=(14.6, 30.8)),
                        note=("quick: speeds around the two 2 Omega peaks only. " if quick else "")
                        + f"Unstable speeds ({lo / HZ:.1f}-{hi / HZ:.1f} Hz, eigenvalues) diverge and are shaded; the "
                          "measured curves of Fig. 4.15 are not reproduced."))
    items.append(_table_4_3(p1, p2))
    # Fig. 4.14: run-up of the rig at 4.71 rad/s^2
    start = 50.0 * HZ if quick else 0.0
    run = simulate(rig, accel=4.71, start_speed=start, stop_speed=90 * HZ, limit=1.5e-3)
    s = run.to_dict()
    items.append(Figure("Fig. 4.14", "Dynamic responses in the time domain of the disks in z-direction, run-up at "
                        "4.71 rad/s^2 towards 90 Hz", plot_time_history(run, normalize=False, hz=True),
                        note=(f"from {start / HZ:.0f} Hz; " if quick else "from rest; ")
                        + (f"passed the 1.5 mm safety-bearing clearance at t = {s['diverged_at_time']:.2f} s, "
                           f"{s['diverged_at_speed'] / HZ:.2f} Hz (seed: grows without bound above 58.5 Hz; "
                           f"the eigenvalues give instability from {lo / HZ:.2f} Hz)"
                           if s["diverged"] else s["status"])))

    sg = spectrogram(run, disk=0, fmax=200.0)
    items.append(Figure("Fig. 4.10", "Dynamic responses in the spectrogram of disk 1 in z-direction, the rotor "
                        "operated by constant angular acceleration (simulated counterpart of the measured figure)",
                        plot_spectrogram(sg), note=f"the run-up of Fig. 4.14 ({'from 50 Hz, ' if quick else ''}"
                                                    "Hann windows, half overlap); Omega and 2 Omega lines dashed"))
    items += _rig_in_contact(start)
    orbit_speeds = np.array([1.0, 18.0, 30.0]) * HZ
    orbits = simulate(rig, speed=orbit_speeds, duration=3.5 * 2 * np.pi / orbit_speeds.min(), limit=1.5e-3)
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2))
    for k, (ax, w) in enumerate(zip(axes, orbit_speeds)):
        plot_orbit(orbits, ax=ax, run=k, revolutions=3.0)
        ax.set_title(f"Omega/2pi = {w / HZ:g} Hz", fontsize=10)
        ax.set_xlabel("y [m]")
        ax.set_ylabel("z [m]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(fontsize=7)
    fig.tight_layout()
    items.append(Figure("Fig. 4.8", "Orbits of the disks at rotational speeds 1, 18 and 30 Hz (simulated "
                        "counterpart of the measured orbits; 18 and 30 Hz lie near the 2 Omega peaks)", fig,
                        note="steady state at constant speed, gravity and unbalance, last three revolutions"))
    w0 = natural_frequencies(load_case("model1", SEC_2_11 + ["sections.flat.anisotropy=0.0"]))[0]
    text = ("Time integration (RK4, numba) of the full equations with unbalance, gravity and damping. Spectral maps "
            "start on the harmonic steady state (no transient), keep an integer number of revolutions and use a "
            f"Hann window. The run-up alpha = {ALPHA:g} rad/s^2 is the seed's 0.02 omega_1^2 (here "
            f"{0.02 * w0 ** 2:.0f} rad/s^2, with omega_1 = {w0:.1f} rad/s of model 1 at mu_W = 0, the square shaft); "
            "it is used for every mu_W, as in the seed. The eccentricity of models 1 and 3 follows from the seed's "
            "(eps/kappa)^2 = 1e-5 with kappa^2 = Theta_p/m. " + fitted_note()
            + f" Test rig: Theta_p = {sci(rig.disks[0].polar_inertia)} kg m^2 assumed (the seed gives none).")
    return [Section("time-response", "Time responses, spectral maps and run-ups", 40, items, text)]
