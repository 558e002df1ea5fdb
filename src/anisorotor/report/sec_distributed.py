"""Beyond the massless shaft: distributed shaft mass, shear and massive supports (report section).

Three tables: Friswell et al.'s Example 5.9.1 against ROSS 2.3's numbers (the
round-shaft limit of the distributed Timoshenko model), the test rig's first
four natural frequencies as the mesh is refined, and the rig's measured
frequencies (Table 4.1) against the massless model, the model with the shaft's
mass, and with assumed damper and bearing masses -- the seed's own explanation
of its gap (Sec. 4.3).  The full variant adds the twisted shaft's unstable
areas with distributed mass (the trend of Tables C.4-C.5).
"""

from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np

from anisorotor.report.base import Row, Section, Table, fitted_note, sci
from anisorotor.report.sec_rigid import RIG_MEASURED_HZ, RIG_SEED_HZ, TWISTED
from anisorotor import load_case
from anisorotor.analysis.eigen_stability import unstable_intervals
from anisorotor.analysis.modal import modal, natural_frequencies
from anisorotor.cases.files import build_rotor, load_raw, validate

__all__ = ["sections", "rig_variant", "FRISWELL_ROSS", "RIG_MEASURED_HZ", "DAMPER_MASS", "BEARING_STIFFNESS",
           "BEARING_MASS"]

#: ROSS 2.3's lateral natural frequencies of Friswell's Example 5.9.1 (rad/s): at rest and at 4000 rpm
FRISWELL_ROSS = {0.0: [86.66, 86.66, 274.31, 274.31, 716.79, 716.79],
                 4000.0 * np.pi / 30.0: [85.39, 87.80, 251.78, 294.71, 600.18, 827.08]}
#: assumed moving mass of each of the rig's two external dampers (kg); the seed gives none
DAMPER_MASS = 0.2
#: assumed radial stiffness (N/m) and moving mass (kg) of each "quasi-rigid" self-aligning ball bearing
BEARING_STIFFNESS = 2.0e7
BEARING_MASS = 0.05


def rig_variant(divisions: int = 1, damper_mass: float = 0.0, bearing_stiffness: float | None = None,
                bearing_mass: float = 0.0, shaft: str = "distributed"):
    """The test rig (built-in case ``test-rig``) with the dampers' positions as nodes.

    The middle section (0.18 m at 30 deg) is split at the dampers, 55 mm from
    each disk (Sec. 4.1.1), so the nodes are: supports 0, 1, 6, 7, disks 2 and
    5, dampers 3 and 4.  ``damper_mass`` puts a point mass at each damper;
    ``bearing_stiffness`` replaces the four pinned supports with isotropic
    flexible bearings of that stiffness and ``bearing_mass``.

    Examples
    --------
    >>> r = rig_variant(shaft="massless")
    >>> from anisorotor import natural_frequencies
    >>> [round(float(f), 2) for f in natural_frequencies(r)[:2] / (2 * np.pi)]
    [26.51, 34.82]
    """
    _, raw = load_raw("test-rig")
    raw = copy.deepcopy(raw)
    els = raw["elements"]
    raw["elements"] = els[:2] + [dict(els[2], length=x) for x in (0.055, 0.07, 0.055)] + els[3:]
    for e in raw["elements"]:
        e["divisions"] = int(divisions)
    raw["disks"][0]["node"], raw["disks"][1]["node"] = 2, 5
    if bearing_stiffness:
        raw["bearings"] = [{"node": n, "kind": "flexible", "stiffness_z": bearing_stiffness,
                            "stiffness_y": bearing_stiffness, "mass": bearing_mass} for n in (0, 1, 6, 7)]
        raw.pop("damping", None)  # the table is of undamped frequencies; internal damping needs rigid bearings
    else:
        raw["bearings"] = [{"node": n, "kind": "rigid"} for n in (0, 1, 6, 7)]
    if damper_mass:
        raw["point_masses"] = [{"node": 3, "mass": damper_mass}, {"node": 4, "mass": damper_mass}]
    raw.setdefault("model", {})["shaft"] = shaft
    return build_rotor(validate(raw, "test-rig variant"), "test-rig variant")


def _hz(rotor) -> np.ndarray:
    return natural_frequencies(rotor)[:4] / (2.0 * np.pi)


def _friswell() -> Table:
    rotor = load_case("friswell-5.9.1")
    rows = []
    for speed, ref in FRISWELL_ROSS.items():
        got = modal(rotor, speed).fixed_frame_frequencies[:6]
        rpm = speed * 30.0 / np.pi
        rows += [Row(f"{rpm:.0f} rpm, mode {k + 1}", r, float(g), "rad/s", 1e-3, kind="peer")
                 for k, (r, g) in enumerate(zip(ref, got))]
    return Table("Friswell Ex. 5.9.1", "Round steel shaft on 1 MN/m bearings, 6 Timoshenko elements: lateral "
                 "natural frequencies in the fixed frame (published: ROSS 2.3)", rows,
                 "Distributed consistent mass, rotary inertia, Cowper shear coefficient, rotating-frame "
                 "formulation; ROSS's 650.41 rad/s mode is torsional and has no counterpart here.")


def _mesh_table(quick: bool) -> Table:
    rows, consistent, lumped = [], [], []
    for n in ((1, 2, 4) if quick else (1, 2, 4, 8, 16)):
        consistent.append(_hz(rig_variant(divisions=n)))
        rows += [Row(f"consistent, divisions {n}, f{k + 1}", None, float(x), "Hz")
                 for k, x in enumerate(consistent[-1])]
    for n in ((1, 4, 16) if quick else (1, 2, 4, 8, 16, 32)):
        r = rig_variant(divisions=n)
        r = replace(r, model=dict(r.model, mass_matrix="lumped"))
        lumped.append(_hz(r))
        rows += [Row(f"lumped, divisions {n}, f{k + 1}", None, float(x), "Hz") for k, x in enumerate(lumped[-1])]
    one = 100 * float(np.max(np.abs(consistent[0] / consistent[-1] - 1.0)))
    below = [f"f{k + 1}" for k in range(4) if np.all(np.diff(np.array(lumped)[:, k]) >= 0.0)]
    last = 100 * float(np.max(np.abs(lumped[-1] / consistent[-1] - 1.0)))
    return Table("Mesh convergence", "Test rig with the shaft's mass (steel, 7850 kg/m^3, consistent mass, "
                 "rotary inertia): the first four natural frequencies at rest, undamped, as every element "
                 "is divided into N equal sub-elements", rows,
                 f"With one element per section the consistent mass matrix is within {one:.2g} % of its finest "
                 "mesh; the lumped one (translation and rotary inertia lumped at the nodes) comes within "
                 f"{last:.2g} % of it at the finest lumped mesh"
                 + (f", {', '.join(below)} from below." if below else ", not monotonically."))


def _measured_table() -> Table:
    variants = [
        ("massless shaft (seed's model)", rig_variant(shaft="massless")),
        ("+ shaft mass", rig_variant()),
        (f"+ dampers {DAMPER_MASS} kg each", rig_variant(damper_mass=DAMPER_MASS)),
        (f"+ bearings {BEARING_STIFFNESS:.0e} N/m, {BEARING_MASS} kg",
         rig_variant(damper_mass=DAMPER_MASS, bearing_stiffness=BEARING_STIFFNESS, bearing_mass=BEARING_MASS)),
    ]
    rows = []
    for name, rotor in variants:
        rows += [Row(f"{name}: f{k + 1}", m, float(x), "Hz", kind="repeat")
                 for k, (m, x) in enumerate(zip(RIG_MEASURED_HZ, _hz(rotor)))]
    return Table("Table 4.1 (extended)", "Test rig: measured natural frequencies (published) against the model "
                 "with the masses the seed names as the cause of its gap", rows,
                 f"Undamped, at rest. The damper ({DAMPER_MASS} kg at 55 mm from each disk) and bearing masses "
                 "and the bearing stiffness are assumptions (the seed gives none), as is the disk inertia, Theta_p = "
                 f"{sci(variants[0][1].disks[0].polar_inertia)} kg m^2; the seed's own massless values are "
                 + ", ".join(f"{f:g}" for f in RIG_SEED_HZ) + " Hz (with D_a = 0.18). The measured values are "
                 "compared in Table 4.1 first: here they count as repeats.")


def _twisted_table() -> Table:
    from anisorotor import load_case

    rows, shift = [], []
    for n in (3, 6, 24):
        ov = ["model.shaft='distributed'", "material.density=7850.0"]
        res = unstable_intervals(load_case(f"twisted{n}", ov), 0.0, 1200.0, n_grid=401)
        seed = [x for area in TWISTED[n][0.3][1] for x in area]  # the massless areas at mu_W = 0.3
        for k, (a, b) in enumerate(res.unstable[:3]):
            rows += [Row(f"{n} elements, area {k + 1} lower", None, float(a), "rad/s"),
                     Row(f"{n} elements, area {k + 1} upper", None, float(b), "rad/s")]
        if len(res.unstable) == 3:
            shift += [100 * (1.0 - x / s) for x, s in zip(np.ravel(res.unstable), seed)]
    return Table("Tables C.4-C.5 (distributed)", "Twisted shaft (0..60 deg, mu_W = 0.3) with the shaft's "
                 "mass: unstable areas as the twist is discretised more finely", rows,
                 "The seed's massless areas at mu_W = 0.3 move the same way ("
                 + " -> ".join(f"{TWISTED[n][0.3][1][0][0]:.2f}" for n in (3, 6, 24))
                 + f" rad/s for the first lower boundary); the shaft's mass lowers the boundaries by "
                 f"{min(shift, default=np.nan):.1f} to {max(shift, default=np.nan):.1f} % against them. "
                 + fitted_note())


def sections(quick: bool) -> list[Section]:
    """The report section: quick (a few seconds) or full (adds the twisted shaft)."""
    items = [_friswell(), _mesh_table(quick), _measured_table()]
    if not quick:
        items.append(_twisted_table())
    text = ("With [model] shaft = \"distributed\" every shaft element carries its consistent (or lumped) "
            "translational mass rho A and rotary inertia rho T(beta), with the rotating-frame Coriolis, "
            "gyroscopic and centrifugal terms of each slice; shear = true makes it a Timoshenko element. "
            "The massless model stays the default and is the limit density -> 0. Assumed parameters: the test "
            f"rig's disk inertia, Theta_p = {sci(rig_variant(shaft='massless').disks[0].polar_inertia)} kg m^2 (the "
            "seed gives none), and the damper and bearing values named in the tables.")
    return [Section("distributed-shaft", "Beyond the massless shaft: distributed mass and massive supports", 60,
                    items, text)]
