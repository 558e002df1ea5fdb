"""Held-out round-shaft rotors built by ROSS itself (2.3 or 3.1), for the import cross-checks.

Pure ROSS (no anisorotor): ``tests/test_ross_import.py`` builds them with ROSS 2.3 at test time and
``tools/ross31_reference.py`` with ROSS 3.1 in a Python 3.13 environment.  Each rotor has hollow and
tapered shaft elements of two materials, disks, two cross-coupled journal bearings whose eight
coefficients are tabulated over speed (five points) and a seal with cross-coupled stiffness (with
ROSS 3.1 tabulated over speed and whirl frequency, a 2-D table); the
random draw is fixed by the seed.  (No point mass: ROSS runs a PointMass only on a support node, an
``n_link`` of a bearing, which anisorotor does not import.)
"""

from __future__ import annotations

import numpy as np

#: the speeds the modal cross-check runs at (rad/s): between the table points (0, 250, ..., 1000)
SPEEDS = (180.0, 610.0)


def _table(rng, base, slope, n=5):
    """A smooth, monotone coefficient table over the speed points: base (1 + slope s / s_max)^p."""
    s = np.linspace(0.0, 1.0, n)
    return (base * (1.0 + slope * s) ** rng.uniform(0.8, 1.6)).tolist()


def speed_axis(n=5):
    return np.linspace(0.0, 1000.0, n).tolist()


def build_rotor(rs, seed: int, n_elements: int | None = None):
    """ROSS rotor number ``seed`` (rs: the imported ``ross`` package); ``n_elements`` fixes the mesh."""
    rng = np.random.default_rng(seed)
    steel = rs.Material(name="steel_ref", rho=7810.0, E=211e9, G_s=81.2e9)
    alloy = rs.Material(name="alloy_ref", rho=rng.uniform(4400, 8900), E=rng.uniform(1.1e11, 2.0e11),
                        G_s=rng.uniform(4.2e10, 7.7e10))
    n_el = int(rng.integers(6, 10))
    n_el = n_elements or n_el
    length = rng.uniform(0.8, 1.4) / n_el
    shaft = []
    for k in range(n_el):
        odl = rng.uniform(0.045, 0.07)
        idl = rng.choice([0.0, rng.uniform(0.01, 0.025)])
        taper = k in (1, n_el - 2)
        odr = odl * rng.uniform(0.8, 1.2) if taper else odl
        idr = idl * rng.uniform(0.8, 1.1) if taper else idl
        shaft.append(rs.ShaftElement(L=length, idl=idl, odl=odl, idr=idr, odr=odr,
                                     material=alloy if k % 3 == 2 else steel, shear_effects=True,
                                     rotary_inertia=True, gyroscopic=True))
    nodes = sorted(rng.choice(np.arange(2, n_el - 1), size=2, replace=False))
    disks = []
    for n in nodes:
        m = rng.uniform(10, 40)
        ip = m * rng.uniform(0.008, 0.02)
        disks.append(rs.DiskElement(n=int(n), m=m, Ip=ip, Id=ip * rng.uniform(0.5, 0.6)))
    version = int(rs.__version__.split(".")[0])
    axis = {"frequency" if version < 3 else "speed": speed_axis()}
    bearings = []
    for n in (0, n_el):
        k = 10 ** rng.uniform(7.0, 7.8)
        q = rng.uniform(0.1, 0.4) * k
        c = k * rng.uniform(2e-5, 6e-5)
        bearings.append(rs.BearingElement(
            n=n, kxx=_table(rng, k, 0.8), kyy=_table(rng, 1.4 * k, 0.6), kxy=_table(rng, 0.3 * q, 2.0),
            kyx=[-v for v in _table(rng, q, 2.0)], cxx=_table(rng, c, -0.3), cyy=_table(rng, 1.2 * c, -0.3),
            cxy=_table(rng, 0.1 * c, 0.5), cyx=[-v for v in _table(rng, 0.05 * c, 0.5)], **axis))
    seal_node = int(rng.integers(1, n_el))
    while seal_node in nodes:
        seal_node = int(rng.integers(1, n_el))
    ks = 10 ** rng.uniform(5.5, 6.3)
    if version < 3:
        bearings.append(rs.SealElement(n=seal_node, kxx=ks, kyy=ks, kxy=0.5 * ks, kyx=-0.5 * ks,
                                       cxx=ks * 1e-4, cyy=ks * 1e-4))
    else:  # ROSS 3.1's 2-D table, over speed and whirl frequency (evaluated on its diagonal)
        grid = {"speed": speed_axis(), "frequency": speed_axis()}
        s, f = np.meshgrid(np.linspace(0, 1, 5), np.linspace(0, 1, 5), indexing="ij")
        direct = (ks * (1 + 0.5 * s + 0.2 * f ** 2)).tolist()
        cross = (0.5 * ks * (1 + s) * (1 + 0.3 * f)).tolist()
        bearings.append(rs.SealElement(n=seal_node, kxx=direct, kyy=direct, kxy=cross,
                                       kyx=(-np.asarray(cross)).tolist(), cxx=ks * 1e-4, cyy=ks * 1e-4, **grid))
    return rs.Rotor(shaft, disks, bearings)


def lateral_eigenvalues(rotor, speed, num_modes=None):
    """ROSS's eigenvalues at ``speed`` whose modes are lateral (x, y, alpha, beta carry most of the
    mode's amplitude, not the axial z or torsion theta), with positive imaginary part, ascending.
    ``num_modes``: ROSS's sparse solver for that many eigenvalues nearest zero (the lowest), called as
    ``run_modal(speed, num_modes, sparse=True)`` calls it (``Rotor._eigen``) without run_modal's
    mode-shape post-processing (ROSS 2.3 spends about 25 s on it for the compressor); None: all, dense,
    by ``run_modal`` itself.
    """
    if num_modes is None:
        modal = rotor.run_modal(speed=speed, num_modes=2 * rotor.ndof, sparse=False)
        ev, vec = np.asarray(modal.evalues), np.asarray(modal.evectors)
    else:
        ev, vec = (np.asarray(a) for a in rotor._eigen(speed, num_modes=num_modes, sparse=True))
    nd = rotor.ndof
    disp = vec[:nd, :] if vec.shape[0] == 2 * nd else vec
    lateral = np.isin(np.arange(disp.shape[0]) % rotor.number_dof, [0, 1, 3, 4])
    share = np.sum(np.abs(disp[lateral]) ** 2, axis=0) / np.sum(np.abs(disp) ** 2, axis=0)
    keep = (share > 0.5) & (ev.imag > 1e-6)
    out = ev[keep]
    return out[np.argsort(out.imag)]
