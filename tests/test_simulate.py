"""Time-domain simulation against the eigen-analysis, the harmonic solution and the seed (Secs. 2.10-2.11, 4.2)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from anisorotor import load_case, natural_frequencies
from anisorotor.equations import equations
from anisorotor.cli import main
from anisorotor.analysis.modal import modal
from anisorotor.timedomain.simulate import compile_model, harmonic_response, simulate
from anisorotor.timedomain.spectral import spectral_map
from anisorotor.analysis.eigen_stability import unstable_intervals
from hypothesis import given, settings
from hypothesis import strategies as st

HZ = 2 * np.pi
SEC_2_11 = ["damping.internal_ratio=0.001", "damping.external_ratio=0.02"]  # Sec. 2.11
ALPHA = 551.0  # rad/s^2, Sec. 2.11


def _log_norm_slope(res, n):
    st, t = res.state[0], res.time[0]
    ok = np.isfinite(t)
    lnn = np.log(np.linalg.norm(st[ok, :n], axis=1))
    late = t[ok] > 0.5 * t[ok][-1]
    return np.polyfit(t[ok][late], lnn[late], 1)[0]


@pytest.mark.parametrize("method", ["rk4", "dopri5"])
def test_free_response_grows_at_max_real_eigenvalue(method):
    rotor = load_case("model3")  # undamped, unstable 1.0002-1.3051 omega_1 (Fig. 2.13)
    w = 1.15 * natural_frequencies(rotor)[0]
    g = modal(rotor, w).max_growth
    assert g > 0
    x0 = np.random.default_rng(0).normal(size=8) * 1e-7
    res = simulate(rotor, speed=w, duration=12.0 / g, initial=x0, gravity=False, unbalance=False,
                   record="state", limit=1.0, method=method)
    assert res.status == ["completed"]
    assert abs(_log_norm_slope(res, 4) / g - 1.0) < 0.02


def test_undamped_energy_bounded_outside_unstable_area():
    rotor = load_case("model3")
    w = 0.8 * natural_frequencies(rotor)[0]
    assert modal(rotor, w).max_growth <= 1e-9
    x0 = np.random.default_rng(1).normal(size=8) * 1e-6
    res = simulate(rotor, speed=w, duration=5.0, initial=x0, gravity=False, unbalance=False, record="state",
                   limit=1.0)
    sys = equations(rotor)
    q, v = res.state[0][:, :4], res.state[0][:, 4:]
    k = sys.mats["K0"] + w**2 * sys.mats["K2"]  # rotating-frame Hamiltonian of the gyroscopic system
    e = 0.5 * np.einsum("ti,ij,tj->t", v, sys.mats["M"], v) + 0.5 * np.einsum("ti,ij,tj->t", q, k, q)
    assert e.max() / e[0] < 1.01 and e.min() / e[0] > 0.99


@pytest.mark.parametrize("method", ["rk4", "dopri5"])
def test_steady_state_matches_harmonic_solution(method):
    rotor = load_case("model1", SEC_2_11)
    w = 80.0
    res = simulate(rotor, speed=w, duration=8.0, initial="rest", method=method, record="state", limit=1.0)
    h = harmonic_response(rotor, w)
    t = res.time[0]
    late = t > 7.5
    ref = np.array([h.state(a)[:4] for a in res.angle[0][late]])
    err = np.abs(res.state[0][late, :4] - ref).max() / np.abs(ref).max()
    assert err < 5e-3
    # and the fixed-frame Omega component (unbalance) alone
    hz = h.disk_components(1)["z1"]
    assert hz > 0


def test_batch_equals_single_runs():
    rotor = load_case("model1", SEC_2_11)
    both = simulate(rotor, speed=[60.0, 90.0], duration=0.2)
    one = simulate(rotor, speed=90.0, duration=0.2)
    assert np.allclose(both.zeta[1], one.zeta[0], rtol=0, atol=1e-14)
    assert both.to_xarray()["z"].dims == ("run", "sample", "disk")


def _runup_peak(overrides):
    rotor = load_case("model1", SEC_2_11 + overrides)
    res = simulate(rotor, accel=ALPHA, duration=0.6, limit=1.0)  # from rest for 0.6 s (Sec. 2.11)
    assert res.status == ["completed"]
    z = res.z[0, :, 0] / rotor.disks[0].eccentricity
    i = int(np.nanargmax(np.abs(z)))
    return float(np.abs(z[i])), float(res.speed[0, i]), float(natural_frequencies(rotor)[0])


def test_runup_peak_grows_with_anisotropy_fig_2_19():
    peaks = []
    for mu in (0.0, 0.2, 0.3, 0.5):
        p, w, w1 = _runup_peak([f"sections.flat.anisotropy={mu}"])
        assert w > w1  # the peak of a run-up lies above the first critical speed
        peaks.append(p)
    assert np.all(np.diff(peaks) > 0), peaks


def test_runup_peak_falls_with_orientation_difference_fig_2_20():
    peaks = []
    for db in (0, 30, 45, 60):
        p, w, w1 = _runup_peak([f"elements.1.orientation_deg={db}"])
        assert w > w1
        peaks.append(p)
    assert np.all(np.diff(peaks) < 0), peaks


def test_eccentricity_matches_gyration_radius_ratio():
    d = load_case("model1").disks[0]
    kappa2 = d.polar_inertia / d.mass
    assert d.eccentricity**2 / kappa2 == pytest.approx(1e-5, rel=0.05)  # (eps/kappa)^2 = 1e-5


def test_spectral_map_model3_fig_2_14():
    rotor = load_case("model3")  # undamped: harmonic start (no transient to drop)
    w1 = natural_frequencies(rotor)[0]
    smap = spectral_map(rotor, np.linspace(0.3, 0.8, 26) * w1, revolutions=16)
    assert not smap.diverged.any()
    # Omega and 2 Omega dominate every spectrum
    i1, i2 = np.argmin(abs(smap.orders - 1)), np.argmin(abs(smap.orders - 2))
    for s in range(len(smap.speeds)):
        a = smap.z[s, :, 0].copy()
        top = set(np.argsort(a)[-2:])
        assert {i1, i2} & top
    peaks = smap.peak_speeds(2) / w1
    assert len(peaks) == 1 and 0.5 <= peaks[0] <= 0.6  # weight-critical near half the first critical
    # the time integration agrees with the harmonic solution at each speed
    for s in (0, 12, 25):
        hc = harmonic_response(rotor, smap.speeds[s]).disk_components(1)
        assert smap.z1[s, 0] == pytest.approx(hc["z1"], rel=1e-3)
        assert smap.z2[s, 0] == pytest.approx(hc["z2"], rel=1e-3)


def test_test_rig_runup_diverges_in_unstable_interval():
    """Seed Sec. 4.2.3: run-up at 4.71 rad/s^2 grows without bound above 58.5 Hz.

    Cheaper but faithful: the run starts at 50 Hz on its steady state instead of at rest
    (below 50 Hz the damped rig, D_a = 0.18, is stable except for a 0.5 Hz sliver at
    47.3-47.8 Hz which the slow run-up passes without growth; the full run from rest
    diverges at the same speed, see docs/time-domain.md).

    Below the interval the slow run-up stays on its steady state: from 51 to 54 Hz it follows, sample
    by sample, the harmonic solution (a linear solve in the frequency domain) at the run's
    instantaneous speed and angle."""
    rotor = load_case("test-rig")
    unstable = unstable_intervals(rotor, 50 * HZ, 90 * HZ).to_dict()["unstable"]
    lo = unstable[-1][0]
    assert 57.0 * HZ < lo < 58.5 * HZ
    res = simulate(rotor, accel=4.71, start_speed=50 * HZ, stop_speed=90 * HZ, limit=1.5e-3)
    assert res.status == ["diverged"]
    assert lo < res.end_speed[0] < 58.6 * HZ
    ok = np.isfinite(res.time[0])
    assert np.all(np.isfinite(res.z[0][ok]))
    comp = compile_model(rotor)
    w, angle = res.speed[0][ok], res.angle[0][ok]
    got = np.stack([res.zeta[0][ok], res.eta[0][ok]], axis=-1)  # (samples, disks, 2)
    for j in np.flatnonzero((w >= 51 * HZ) & (w <= 54 * HZ))[::97]:
        h = harmonic_response(comp, w[j])
        x = h.state(angle[j])
        ref = np.array([[x[h.dofs.index((d, c))] for c in ("zeta", "eta")] for d in res.disk_nodes])
        assert np.abs(got[j] - ref).max() < 1e-3 * np.abs(ref).max(), w[j] / HZ


def test_test_rig_spectral_map_2omega_peaks_table_4_3():
    rotor = load_case("test-rig")
    speeds = np.concatenate([np.linspace(13.0, 16.5, 8), np.linspace(29.0, 32.5, 8)]) * HZ
    smap = spectral_map(rotor, speeds, revolutions=16)
    disk2 = 1  # RW2 (Fig. 4.13)
    p1 = smap.peak_speeds(2, disk2, hi=20 * HZ) / HZ
    p2 = smap.peak_speeds(2, disk2, lo=25 * HZ) / HZ
    assert len(p1) == 1 and abs(p1[0] / 14.6 - 1) < 0.05
    assert len(p2) == 1 and abs(p2[0] / 30.8 - 1) < 0.05


def test_driving_torque_capture_and_pass():
    rotor = load_case("model1", SEC_2_11)
    w1 = natural_frequencies(rotor)[0]
    w2 = natural_frequencies(rotor)[1]
    small = simulate(rotor, torque=0.02, start_speed=80.0, duration=6.0, limit=1.0)
    # without the resonance the torque would take it to 80 + 0.02/Theta_p * 6 = 139 rad/s, well past omega_1
    assert 80.0 + 0.02 / rotor.disks[0].polar_inertia * 6.0 > 1.3 * w1
    assert small.status == ["completed"] and np.nanmax(small.speed[0]) < w1
    large = simulate(rotor, torque=0.5, start_speed=80.0, stop_speed=1.05 * w2, duration=6.0, limit=1.0)
    assert large.status == ["reached stop speed"] and large.end_speed[0] > w2


def test_torque_without_shaft_forces_is_rigid_body():
    rotor = load_case("model1", ["disks.0.eccentricity=0.0"])
    res = simulate(rotor, torque=1e-3, start_speed=10.0, duration=0.5, gravity=False, initial="rest")
    alpha = 1e-3 / rotor.disks[0].polar_inertia
    assert res.end_speed[0] == pytest.approx(10.0 + alpha * res.end_time[0], rel=1e-12)


def test_divergence_stops_cleanly_without_warnings(recwarn):
    rotor = load_case("model3")
    w = 1.15 * natural_frequencies(rotor)[0]
    res = simulate(rotor, speed=w, duration=50.0, limit=1e-3)
    assert res.status == ["diverged"] and res.end_time[0] < 50.0
    assert len(recwarn) == 0


def test_cli_simulate_json(capsys, tmp_path):
    out = tmp_path / "r.nc"
    assert main(["simulate", "model1", "--speed", "80", "--duration", "0.2", "--json", "--out", str(out),
                 "--quiet"]) == 0
    d = json.loads(capsys.readouterr().out)
    for key in ("peak_amplitude", "peak_speed", "diverged", "diverged_at_speed"):
        assert key in d
    assert d["diverged"] is False and d["diverged_at_speed"] is None
    import xarray as xr

    ds = xr.open_dataset(out, engine="h5netcdf")
    assert set(ds.data_vars) >= {"y", "z", "zeta", "eta", "speed", "angle"}


@pytest.mark.parametrize("argv", [
    ["simulate", "model1", "--speed", "80"],
    ["simulate", "model1", "--speed", "nan", "--duration", "1"],
    ["simulate", "model1", "--accelerate", "10", "--from", "100", "--to", "50"],
    ["simulate", "model1", "--speed", "80", "--duration", "1", "--limit", "-1"],
    ["simulate", "model1", "--torque", "0.1"],
    ["simulate", "model1", "--speed", "80", "--duration", "1", "--plot", "x.txt"],
    ["spectral-map", "model1", "--from", "10", "--to", "5", "--steps", "3"],
])
def test_cli_bad_input(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("anisorotor: error: --")


def test_cli_spectral_map_and_plots(tmp_path, capsys):
    plot = tmp_path / "m.png"
    assert main(["spectral-map", "model3", "--from", "40", "--to", "70", "--steps", "4", "--revolutions", "8",
                 "--plot", str(plot), "--out", str(tmp_path / "m.nc"), "--json", "--quiet"]) == 0
    assert plot.exists() and (tmp_path / "m-components.png").exists()
    assert "order2_peaks_hz" in json.loads(capsys.readouterr().out)
    assert main(["orbit", "model1", "--speed", "50", "--revolutions", "5", "--plot", str(tmp_path / "o.png"),
                 "--quiet"]) == 0
    assert main(["spectrogram", "model1", "--accelerate", "551", "--to", "200", "--limit", "1", "--plot",
                 str(tmp_path / "s.png"), "--quiet"]) == 0
    assert (tmp_path / "o.png").exists() and (tmp_path / "s.png").exists()


def test_periodic_bearings_fourier_matches_condensed_at_phase():
    """The integrator's Fourier series in 2 phi of M^-1 K0 (fitted to the phase-wise condensation) against
    the condensed stiffness computed without the condensation: the inverse of the retained block of the
    full flexibility at that phase (a Schur-complement identity), at a phase off the fitting grid."""
    from anisorotor.equations import assemble

    rotor = load_case("flexible3-mu03")  # massless anisotropic bearings: condensed per phase
    c = compile_model(rotor)
    nh = c.H + 1
    full = assemble(rotor)
    keep = [full.dofs.index(d) for d in c.system.dofs]
    assert len(keep) < full.n  # the bearing nodes are condensed away
    for phi in (0.3, 1.1):
        w = [np.cos(order * phi) if kind == 0 else np.sin(order * phi) for order, kind, *_ in c.harm]
        k0 = sum(w[h] * c.mats[nh + h] for h in range(nh))
        flex = np.linalg.inv(full.stiffness(0.0, phase=phi))[np.ix_(keep, keep)]
        ref = np.linalg.solve(full.mats["M"][np.ix_(keep, keep)], np.linalg.inv(flex))
        assert np.abs(k0 - ref).max() < 1e-8 * np.abs(ref).max()
    res = simulate(rotor, accel=200.0, stop_speed=100.0, limit=1.0)
    assert res.status == ["reached stop speed"]


def test_rig_spectral_map_1_to_80_hz_table_4_3():
    """The whole constant-speed map of Fig. 4.13 (1-80 Hz, 0.25 Hz steps): the 2 Omega component of
    disk 2 has exactly two peaks, within 5 % of 14.6 and 30.8 Hz (Table 4.3); the unstable speeds
    have no steady state and are left out.

    The map marks those speeds from the eigenvalues (its harmonic start hides the growth for a while),
    so they are checked against the integration itself: free responses (no loads, a random start) at
    every second map speed from 51 to 79 Hz grow exactly where the map says diverged, at the rate of
    the largest real part of the eigenvalues, and decay elsewhere."""
    from anisorotor import spectral_map

    rotor = load_case("test-rig")
    smap = spectral_map(rotor, np.arange(1.0, 80.01, 0.25) * HZ, revolutions=16)
    peaks = smap.peak_speeds(2, 1) / HZ
    np.testing.assert_allclose(peaks, [14.6, 30.8], rtol=0.05)
    sel = np.array([np.argmin(np.abs(smap.speeds - f * HZ)) for f in np.arange(51.0, 80.0, 2.0)])
    assert smap.diverged[sel].any() and not smap.diverged[sel].all()
    x0 = np.random.default_rng(3).normal(size=2 * equations(rotor).n) * 1e-7
    free = simulate(rotor, speed=smap.speeds[sel], duration=3.0, initial=x0, gravity=False, unbalance=False,
                    limit=1.0)
    for k, s in enumerate(sel):
        t = free.time[k]
        ok = np.isfinite(t)
        amp = np.log(np.linalg.norm(np.concatenate([free.zeta[k][ok], free.eta[k][ok]], axis=1), axis=1))
        late = t[ok] > 0.5 * t[ok][-1]
        slope = np.polyfit(t[ok][late], amp[late], 1)[0]
        assert (slope > 0) == smap.diverged[s], smap.speeds[s] / HZ
        if slope > 0:
            assert slope == pytest.approx(modal(rotor, smap.speeds[s]).max_growth, rel=1e-5)


def test_rig_run_up_from_rest_diverges_in_the_unstable_interval():
    """4.71 rad/s^2 from rest towards 90 Hz: the rotor passes its criticals (25-35 Hz) under the 1.5 mm
    safety-bearing clearance and passes that clearance only once inside the unstable interval
    (from its lower boundary by the eigenvalues; seed: grows without bound above 58.5 Hz).

    Seed Sec. 4.2.3 on its simulated run-up (Fig. 4.14): "the moderately higher amplitudes in the
    numerical results occur at times about 39 and 43 seconds where the rotor runs at rotational speeds
    of 29 and 32 Hz ... additional moderately higher amplitudes occur in the simulation at times about
    18 and 20 seconds at rotational speeds 13.5 and 15 Hz".  The envelope of each disk's z (half its
    range in 0.25 Hz bins of speed) peaks there, 2 % allowed for the readings, and stays below a
    quarter of the clearance until the unstable interval."""
    rotor = load_case("test-rig")
    lo = unstable_intervals(rotor, 50 * HZ, 90 * HZ).unstable[-1][0]
    run = simulate(rotor, accel=4.71, start_speed=0.0, stop_speed=90 * HZ, limit=1.5e-3)
    assert run.status == ["diverged"]
    assert lo <= run.end_speed[0] <= 58.5 * 1.02 * HZ
    ok = np.isfinite(run.time[0])
    f = run.speed[0][ok] / HZ
    bins = np.floor(f / 0.25).astype(int)
    centre = (np.arange(bins.max() + 1) + 0.5) * 0.25
    below = centre < lo / HZ - 0.5
    for k, node in enumerate(run.disk_nodes):
        top, bottom = np.full(centre.size, -np.inf), np.full(centre.size, np.inf)
        np.maximum.at(top, bins, run.z[0][ok][:, k])
        np.minimum.at(bottom, bins, run.z[0][ok][:, k])
        env = 0.5 * (top - bottom)
        assert env[below].max() < 1.5e-3 / 4, node
        for (a, b), band in (((13.5, 15.0), (10.0, 20.0)), ((29.0, 32.0), (25.0, 40.0))):
            inside = (centre > band[0]) & (centre < band[1])
            peak = centre[inside][np.argmax(env[inside])]
            assert 0.98 * a <= peak <= 1.02 * b, (node, peak)


@pytest.mark.parametrize("method", ["rk4", "dopri5"])
def test_rig_free_run_up_passes_the_limit_when_the_eigenvalues_say(method):
    """A run-up at 4.71 rad/s^2 inside the unstable interval, without loads, started at 58 Hz on the growing
    eigenvector (its eigenvalue is real: the rotating-frame mode does not oscillate).  The sweep is slow, so
    the mode follows the speed and grows by exp(int g(Omega(t)) dt), g the largest real part of the
    eigenvalues at the instantaneous speed: the run must pass the limit at the time T where that integral
    reaches ln(limit / r0), T found from the eigenvalues alone (1 % allowed for the mode shape changing
    along the sweep)."""
    from scipy.integrate import cumulative_trapezoid

    from anisorotor.analysis.eigen_stability import growth_rate

    rotor = load_case("test-rig")
    w0, alpha, limit, r0 = 58.0 * HZ, 4.71, 1.5e-3, 1e-8
    m = modal(rotor, w0)
    k = int(np.argmax(m.eigenvalues.real))
    lam, v = m.eigenvalues[k], m.right[:, k]
    assert lam.real > 0 and abs(lam.imag) <= 1e-12 * abs(lam)
    x0 = (v * np.exp(-1j * np.angle(v[np.argmax(np.abs(v))]))).real  # the real eigenvector
    radial = [np.hypot(x0[m.dofs.index((d.node, "zeta"))], x0[m.dofs.index((d.node, "eta"))]) for d in rotor.disks]
    x0 = x0 * r0 / max(radial)
    t = np.linspace(0.0, 3.0, 3001)
    exponent = cumulative_trapezoid(growth_rate(equations(rotor), w0 + alpha * t)[0], t, initial=0.0)
    assert exponent[-1] > np.log(limit / r0)  # it is reached within 3 s, and the exponent only grows there
    T = np.interp(np.log(limit / r0), exponent, t)
    run = simulate(rotor, accel=alpha, start_speed=w0, stop_speed=90 * HZ, initial=x0, gravity=False,
                   unbalance=False, limit=limit, method=method)
    assert run.status == ["diverged"]
    assert run.end_time[0] == pytest.approx(T, rel=1e-2)


# --------------------------------------------------------------- reduction with error control (large models)
def _flatted(n, kz, ky, disk_at=(1, 2, 3), ecc=1e-5):
    """A 1.5 m flatted distributed shaft on anisotropic damped bearings (benchmarks/large_periodic.py, smaller)."""
    from anisorotor import Disk, FlexibleBearing, Material, Rotor, ShaftElement
    from anisorotor.model.sections import FlattedCircle

    mat = Material(211e9, 7810.0, 81.2e9)
    els = [ShaftElement(1.5 / n, FlattedCircle(0.05, 0.04), 0.0, mat) for _ in range(n)]
    disks = [Disk(k * n // 4, 15.0, 0.25, 0.13, eccentricity=ecc) for k in disk_at]
    brg = [FlexibleBearing(node, kz, ky, 500.0, 500.0) for node in (0, n)]
    return Rotor(els, disks, brg, model={"shaft": "distributed", "shear": True, "rotary_inertia": True})


def _change(a, b):
    x, y = np.concatenate([a.zeta, a.eta], -1), np.concatenate([b.zeta, b.eta], -1)
    s = min(x.shape[1], y.shape[1])  # the records of two steps may differ by the last sample
    x, y = x[:, :s], y[:, :s]
    return float(np.nanmax(np.abs(x - y)) / np.nanmax(np.abs(y)))


def test_reduced_run_follows_the_full_one_within_its_accuracy():
    rotor = _flatted(12, 1e7, 2e7)
    kw = dict(speed=300.0, duration=2 * 2 * np.pi / 300.0, output_dt=2e-5)
    # rk4 named: above 100 states the default method is newmark (tests/test_implicit.py), rk4 reduced by default
    red, full = simulate(rotor, method="rk4", **kw), simulate(rotor, reduce=False, **kw)
    assert 0 < red.basis < 52 and full.basis == 0 and full.reduction_estimate is None
    assert red.reduction_estimate[0] <= 1e-3 and red.params["step"] > 5 * full.params["step"]
    assert _change(red, full) <= 1e-3
    d = red.to_dict()
    assert d["basis"] == red.basis and d["reduction_estimate"] == red.reduction_estimate[0]
    assert red.to_xarray().attrs["basis"] == red.basis


@settings(max_examples=3, deadline=None, derandomize=True)
@given(st.floats(5e6, 5e7), st.floats(1.1, 3.0), st.floats(200.0, 400.0))
def test_random_reduced_runs_meet_the_accuracy_asked_for(kz, ratio, speed):
    """Small rotors forced reduced: the disk histories within the accuracy of the unreduced run."""
    rotor = _flatted(6, kz, kz * ratio, disk_at=(2,))
    kw = dict(speed=speed, duration=np.pi / speed, output_dt=2e-5)
    red = simulate(rotor, reduce=True, accuracy=1e-3, **kw)
    assert _change(red, simulate(rotor, reduce=False, **kw)) <= 1e-3


def test_reduce_and_accuracy_are_checked_by_name():
    with pytest.raises(ValueError, match="^reduce: "):
        simulate(load_case("model1"), speed=50.0, duration=0.01, reduce="yes")
    with pytest.raises(ValueError, match="^accuracy: "):
        simulate(load_case("model1"), speed=50.0, duration=0.01, accuracy=1e-3)
    with pytest.raises(ValueError, match="^reduce: a driving torque"):
        simulate(_flatted(8, 1e7, 2e7), torque=1.0, duration=0.01, reduce=True)
