"""How the test rig's run-up through its safety bearings depends on the chosen contact parameters.

Prints the markdown table of docs/contacts.md: ``test-rig-contact`` run up at 4.71 rad/s^2 from 283 to
503 rad/s (the issue's run, Figs. 4.9-4.10), one contact parameter changed at a time (both contacts alike).

    python tools/contact_sensitivity.py
"""

from __future__ import annotations

import time

import numpy as np

from anisorotor import load_case, simulate
from anisorotor.timedomain.spectral import spectrogram

HZ = 2 * np.pi
BASE = {"stiffness": 1e7, "damping": 1000.0, "friction": 0.1}
VARIANTS = [("stiffness", 1e6), ("stiffness", 1e8), ("damping", 300.0), ("damping", 3000.0), ("friction", 0.0),
            ("friction", 0.3)]


def run(key=None, value=None):
    sets = [f"contacts.{k}.{key}={value}" for k in (0, 1)] if key else []
    rotor = load_case("test-rig-contact", sets)
    t = time.perf_counter()
    res = simulate(rotor, accel=4.71, start_speed=283.0, stop_speed=503.0)
    wall = time.perf_counter() - t
    spans = res.contacts[0]
    sg = spectrogram(res, disk=0, fmax=400.0)
    wide = sg.speeds[sg.broadband() > 0.5] / HZ
    band = f"{min(c.start_speed for c in spans) / HZ:.1f}-{max(c.end_speed for c in spans) / HZ:.1f}" if spans else "-"
    bb = f"{wide.min():.1f}-{wide.max():.1f}" if wide.size else "-"
    label = "as chosen" if key is None else f"{key} = {value:g}"
    return (f"| {label} | {res.status[0]} | {band} | {sum(c.touches for c in spans)} | {bb} | "
            f"{np.max(res.peak_amplitude[0]) * 1e3:.3f} | {max((c.max_force for c in spans), default=0.0):.0f} | "
            f"{wall:.1f} |")


def main():
    print("| contacts | run | contact (Hz) | touches | broadband (Hz) | peak amplitude (mm) | largest force (N) | "
          "time (s) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    print(run())
    for key, value in VARIANTS:
        print(run(key, value))


if __name__ == "__main__":
    main()
