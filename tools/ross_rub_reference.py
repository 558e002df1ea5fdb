"""ROSS 2.3 rubbing runs on a round rotor, saved as a reference for anisorotor's stator contact.

Run with the venv that has ROSS 2.3 (Python 3.11)::

    python tools/ross_rub_reference.py --out ross_rub_reference.npz

It builds a steel shaft of six Timoshenko elements (ROSS's defaults: shear by Cowper, rotary inertia,
gyroscopic terms), a disk at the middle node, two isotropic bearings, an unbalance on the disk, runs it
at one constant speed from rest with ROSS's own ``Rubbing`` fault (``Rubbing.run``: ROSS's Newmark
integrator, average acceleration, on the full FE model, no reduction) and saves the contact node's
fixed-frame orbit for these cases:

``free``
    no contact (clearance 1 m), the linear unbalance response;
``ross_k``
    ROSS's rubbing with contact stiffness only (damping 0, friction 0): ROSS's force law is then the
    same as anisorotor's, ``-k (r - clearance) e_r`` where ``r > clearance``;
``ross_kc``
    ROSS's rubbing with contact damping, no friction (ROSS's damping is ``-c v`` on the whole velocity
    vector of the node, tangential part included, and is not clipped: it can pull);
``ross_full``
    ROSS's rubbing with damping and friction as ROSS has them (its friction is not tangential, see
    ``ross_friction_directions`` and the report);
``aniso_law``
    the same ROSS rotor and integrator with anisorotor's contact law (``anisorotor.model.contacts``:
    radial spring-dashpot that only pushes, regularized Coulomb friction along the whirl direction on
    the sliding velocity ``r psi' + Omega R``), written here as a ``Rubbing`` subclass;

``ross_k`` and ``aniso_law`` again at half the time step, which bounds ROSS's own time discretization
error (its contact force is explicit: computed from the previous step's state), and ``aniso_law_mu02``,
anisorotor's law at friction 0.2, where the forward rub gives way to backward whirl (ROSS's friction
cannot do that).

Every number needed to build the same rotor elsewhere goes into the ``.npz`` (``param_*`` keys, the
histories ``<case>_t``, ``_x``, ``_y`` and the contact force ``_fx``, ``_fy`` on the node, sampled every
``save_dt``), the parameters and steady-state numbers into a ``.json`` beside it, and the rotor itself is
saved by ROSS (``Rotor.save``) as a ``.toml``, for ``anisorotor import-ross``.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np
import ross as rs

#: the rotor, the unbalance, the speed and the contact, in SI units (ROSS axes: shaft along z, spin from x
#: towards y for a positive speed)
PARAMS = {
    "element_lengths": [0.1] * 6,  # m, six elements, nodes 0..6
    "element_outer_diameters": [0.03] * 6,  # m, solid shaft
    "element_inner_diameters": [0.0] * 6,
    "E": 2.11e11,  # Pa
    "G_s": 8.12e10,  # Pa (Poisson = E / (2 G) - 1)
    "rho": 7810.0,  # kg/m^3
    "disk_node": 3,
    "disk_m": 10.0,  # kg
    "disk_Ip": 0.05,  # kg m^2 (a 0.2 m diameter steel disk's m R^2 / 2)
    "disk_Id": 0.025,  # kg m^2
    "bearing_nodes": [0, 6],
    "bearing_kxx": 1.0e6,  # N/m, both bearings, isotropic, no cross-coupling
    "bearing_kyy": 1.0e6,
    "bearing_cxx": 500.0,  # N s/m
    "bearing_cyy": 500.0,
    "unbalance_node": 3,
    "unbalance_magnitude": 2.0e-4,  # kg m (20 um of the disk's 10 kg)
    "unbalance_phase": 0.0,  # rad: F = m e W^2 (cos(W t + phase), sin(W t + phase))
    "speed": 250.0,  # rad/s, 0.89 of the first critical speed (about 281 rad/s)
    "contact_element": 3,  # ROSS's Rubbing acts on the first (left) node of this shaft element
    "contact_node": 3,
    "clearance": 2.5e-5,  # m
    "contact_stiffness": 5.0e6,  # N/m
    "contact_damping": 200.0,  # N s/m
    "friction": 0.05,  # a forward synchronous full rub; 0.15 and up whirls backwards (aniso_law_mu02)
    "friction_radius": 0.015,  # m: ROSS uses odl / 2 of the contact element, the shaft's radius
    "slip_velocity": 1.0e-3,  # m/s, anisorotor's SLIP_VELOCITY (aniso_law case only)
    "t_end": 1.5,  # s, from rest, constant speed from t = 0
    "dt": 2.0e-5,  # s
    "save_dt": 1.0e-4,  # s, the sampling of the histories saved (the steady-state numbers use every step)
    "steady_revolutions": 10,  # the window the steady-state numbers are taken over (the last ones)
}


def build_rotor(p: dict) -> rs.Rotor:
    """The ROSS rotor of the parameters ``p`` (see ``PARAMS``)."""
    steel = rs.Material(name="steel_rub_reference", rho=p["rho"], E=p["E"], G_s=p["G_s"])
    shaft = [rs.ShaftElement(L, idl, odl, material=steel)
             for L, idl, odl in zip(p["element_lengths"], p["element_inner_diameters"],
                                    p["element_outer_diameters"])]
    disk = rs.DiskElement(n=p["disk_node"], m=p["disk_m"], Id=p["disk_Id"], Ip=p["disk_Ip"])
    bearings = [rs.BearingElement(n=n, kxx=p["bearing_kxx"], kyy=p["bearing_kyy"], cxx=p["bearing_cxx"],
                                  cyy=p["bearing_cyy"]) for n in p["bearing_nodes"]]
    return rs.Rotor(shaft, [disk], bearings)


class AnisorotorLawRubbing(rs.Rubbing):
    """ROSS's ``Rubbing`` machinery with anisorotor's contact force law in place of ROSS's.

    Normal force ``F_n = max(0, k delta + c delta')`` towards the axis, ``delta = r - clearance``,
    ``delta' = (x x' + y y') / r``; friction ``F_t = -mu F_n v / sqrt(v^2 + v0^2)`` along
    ``e_t = (-sin phi, cos phi)`` (the spin's direction for a positive speed), with the sliding velocity
    ``v = e_t . (x', y') + Omega R``.  ``R`` is the contact element's outer radius, as in ROSS.
    """

    def __init__(self, *args, slip_velocity: float, **kwargs):
        super().__init__(*args, **kwargs)
        self.slip_velocity = slip_velocity

    def compute_rubbing_force(self, y, ydot, ang_speed):
        """Force on the contact element's dofs (first node's x and y only) at its state ``y``, ``ydot``."""
        F = np.zeros_like(y)
        r = math.hypot(y[0], y[1])
        delta = r - self.delta
        if delta <= 0.0:
            return F
        er = np.array([y[0], y[1]]) / r
        et = np.array([-er[1], er[0]])
        v_xy = np.array([ydot[0], ydot[1]])
        fn = max(0.0, self.contact_stiffness * delta + self.contact_damping * float(er @ v_xy))
        v = float(et @ v_xy) + ang_speed * self.shaft_elem.odl / 2
        ft = -self.friction_coeff * fn * v / math.sqrt(v * v + self.slip_velocity**2)
        F[0:2] = -fn * er + ft * et
        return F


def ross_friction_directions(rotor: rs.Rotor, p: dict, n_angles: int = 8) -> np.ndarray:
    """ROSS's friction force at rest on the contact ring (no damping), as (angle, radial, tangential)
    parts in units of the normal force, at ``n_angles`` contact angles: what ROSS's law gives in place of
    the tangential ``-mu F_n`` of Coulomb friction against a positive spin.
    """
    fault = rs.Rubbing(rotor, n=p["contact_element"], distance=p["clearance"],
                       contact_stiffness=p["contact_stiffness"], contact_damping=0.0,
                       friction_coeff=p["friction"])
    rows = []
    pen = 0.25 * p["clearance"]
    fn = p["contact_stiffness"] * pen
    for phi in np.linspace(0.0, 2 * np.pi, n_angles, endpoint=False):
        er = np.array([np.cos(phi), np.sin(phi)])
        et = np.array([-er[1], er[0]])
        y = np.zeros(12)
        y[0:2] = (p["clearance"] + pen) * er
        ydot = np.zeros(12)
        ydot[0:2] = 1e-3 * et  # ROSS's damping term divides by |ydot|: keep it non-zero (damping is 0 here)
        friction = fault.compute_rubbing_force(y, ydot, p["speed"])[0:2] + fn * er
        rows.append((phi, friction @ er / fn, friction @ et / fn))
    return np.array(rows)


def run_case(rotor: rs.Rotor, p: dict, case: str, dt: float) -> dict:
    """One constant-speed run from rest of ``case`` (module notes) at time step ``dt``; the contact node's
    orbit, the contact force on it and the wall time.
    """
    kw = dict(n=p["contact_element"], distance=p["clearance"], contact_stiffness=p["contact_stiffness"],
              contact_damping=p["contact_damping"], friction_coeff=p["friction"])
    if case == "free":
        kw.update(distance=1.0)
    elif case == "ross_k":
        kw.update(contact_damping=0.0, friction_coeff=0.0)
    elif case == "ross_kc":
        kw.update(friction_coeff=0.0)
    if case == "aniso_law":
        fault = AnisorotorLawRubbing(rotor, slip_velocity=p["slip_velocity"], **kw)
    else:
        fault = rs.Rubbing(rotor, **kw)
    t = np.arange(0.0, p["t_end"] + 0.5 * dt, dt)
    t0 = time.perf_counter()
    res = fault.run([p["unbalance_node"]], [p["unbalance_magnitude"]], [p["unbalance_phase"]], p["speed"], t)
    wall = time.perf_counter() - t0
    i = rotor.number_dof * p["contact_node"]
    return {"t": t, "x": res.yout[:, i].copy(), "y": res.yout[:, i + 1].copy(),
            "fx": fault.forces[i].copy(), "fy": fault.forces[i + 1].copy(), "wall_s": wall}


def steady(run: dict, p: dict) -> dict:
    """Steady-state numbers over the last ``steady_revolutions`` revolutions: orbit radius max / min,
    penetration, mean contact force, mean centre, and how far the last revolution is from the one before
    (``rev_to_rev``, m: 0 for a periodic, synchronous orbit).
    """
    t, x, y = run["t"], run["x"], run["y"]
    rev = 2 * np.pi / p["speed"]
    last = t >= t[-1] - p["steady_revolutions"] * rev
    r = np.hypot(x[last], y[last])
    one = t >= t[-1] - rev
    back = t[one] - rev  # the orbit one revolution earlier, interpolated (a revolution is not whole steps)
    drift = float(np.max(np.hypot(x[one] - np.interp(back, t, x), y[one] - np.interp(back, t, y))))
    fr = np.hypot(run["fx"][last], run["fy"][last])
    return {"r_max": float(r.max()), "r_min": float(r.min()),
            "penetration_max": float(r.max() - p["clearance"]), "penetration_min": float(r.min() - p["clearance"]),
            "contact_force_mean": float(fr.mean()), "x_mean": float(x[last].mean()),
            "y_mean": float(y[last].mean()), "rev_to_rev": drift, "wall_s": run["wall_s"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="ross_rub_reference.npz", help="the .npz written (and its .toml rotor)")
    ap.add_argument("--t-end", type=float, default=PARAMS["t_end"], help="simulated time (s)")
    args = ap.parse_args(argv)
    p = dict(PARAMS, t_end=args.t_end)
    out = Path(args.out)

    rotor = build_rotor(p)
    assert rotor.shaft_elements[p["contact_element"]].n == p["contact_node"]
    assert math.isclose(rotor.shaft_elements[p["contact_element"]].odl / 2, p["friction_radius"])
    modal = rotor.run_modal(speed=p["speed"], num_modes=8)
    rotor.save(out.with_suffix(".toml"))

    dt = p["dt"]
    cases = [("free", "free", dt, {}), ("ross_k", "ross_k", dt, {}), ("ross_kc", "ross_kc", dt, {}),
             ("ross_full", "ross_full", dt, {}), ("aniso_law", "aniso_law", dt, {}),
             ("ross_k_half_dt", "ross_k", dt / 2, {}), ("aniso_law_half_dt", "aniso_law", dt / 2, {}),
             ("ross_k_quarter_dt", "ross_k", dt / 4, {}), ("aniso_law_quarter_dt", "aniso_law", dt / 4, {}),
             ("aniso_law_mu02", "aniso_law", dt, {"friction": 0.2})]
    data = {f"param_{k}": np.asarray(v) for k, v in p.items()}
    data["param_poisson"] = np.asarray(p["E"] / (2 * p["G_s"]) - 1)
    data["ross_wd_at_speed"] = np.asarray(modal.wd[:4])
    data["ross_log_dec_at_speed"] = np.asarray(modal.log_dec[:4])
    data["ross_friction_directions"] = ross_friction_directions(rotor, p)
    summary = {}
    for name, case, step, override in cases:
        run = run_case(rotor, dict(p, **override), case, step)
        stride = max(1, round(p["save_dt"] / step))
        for key in ("t", "x", "y", "fx", "fy"):
            data[f"{name}_{key}"] = run[key][::stride]
        summary[name] = dict(steady(run, p), dt=step, **override)
        print(name, json.dumps(summary[name]), flush=True)
    for name in ("ross_k", "aniso_law"):
        # ROSS's explicit contact force makes the error first order in dt: the observed order, the
        # extrapolation to dt -> 0 from dt / 2 and dt / 4, and each run's relative error against it
        runs = [summary[name], summary[f"{name}_half_dt"], summary[f"{name}_quarter_dt"]]
        conv = {}
        for k in ("r_max", "penetration_max", "contact_force_mean"):
            f1, f2, f4 = (run[k] for run in runs)
            limit = 2 * f4 - f2
            conv[k] = {"order": math.log2(abs(f1 - f2) / abs(f2 - f4)), "extrapolated": limit,
                       "error_dt": abs(f1 - limit) / abs(limit), "error_half_dt": abs(f2 - limit) / abs(limit),
                       "error_quarter_dt": abs(f4 - limit) / abs(limit)}
        summary[f"{name}_convergence"] = conv
    data["summary_json"] = np.asarray(json.dumps(summary))
    np.savez_compressed(out, **data)
    out.with_suffix(".json").write_text(json.dumps({"ross_version": rs.__version__, "parameters": p,
                                                    "summary": summary}, indent=1) + "\n")
    print(json.dumps(summary, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
