"""Write ROSS 3.1 rotor files and ROSS's own lateral eigenvalues for tests/test_ross_import.py.

Run with ROSS 3.1 (which needs Python 3.13), from the repository root::

    python3.13 -m venv /tmp/ross31 && /tmp/ross31/bin/pip install "ross-rotordynamics==3.1.*"
    /tmp/ross31/bin/python tools/ross31_reference.py [OUTDIR]

It writes, into OUTDIR (default tests/data), ``ross31_rotor_SEED.toml`` (``Rotor.save`` of the held-out
rotors of tools/ross_models.py), ``ross31_compressor.toml`` (ROSS's own ``compressor_example``: layered
shaft elements, seals tabulated over speed) and ``ross31_reference.json``: the ROSS version and, per file
and speed, ROSS's ``run_modal`` lateral eigenvalues ``[re, im]``.  Only ROSS and numpy are imported:
anisorotor need not be installed there.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import ross_models  # noqa: E402

SEEDS = (31, 32)
#: the speed (rad/s) of the compressor's cross-check
COMPRESSOR_SPEED = 900.0


def main(outdir: str = "tests/data") -> None:
    import ross as rs

    if not rs.__version__.startswith("3.1"):
        raise SystemExit(f"ross31_reference: needs ROSS 3.1, found {rs.__version__}")
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    reference: dict = {"ross_version": rs.__version__, "numpy_version": np.__version__, "rotors": {}}
    rotors = [(f"ross31_rotor_{seed}.toml", ross_models.build_rotor(rs, seed), ross_models.SPEEDS) for seed in SEEDS]
    rotors.append(("ross31_compressor.toml", rs.compressor_example(), (COMPRESSOR_SPEED,)))
    for name, rotor, speeds in rotors:
        path = out / name
        path.unlink(missing_ok=True)  # Rotor.save adds to an existing file
        rotor.save(path)
        reference["rotors"][name] = {
            str(speed): [[float(v.real), float(v.imag)] for v in ross_models.lateral_eigenvalues(rotor, speed)]
            for speed in speeds}
    (out / "ross31_reference.json").write_text(json.dumps(reference, indent=1) + "\n")
    print(f"ross31_reference: wrote {len(rotors)} rotors and their eigenvalues to {out}")


if __name__ == "__main__":
    main(*sys.argv[1:])
