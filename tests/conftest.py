import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

REFERENCE = Path(__file__).resolve().parents[1].parent / "shared" / "reference"
if not REFERENCE.is_dir():  # CI clones into another folder with shared/ beside it
    for parent in Path(__file__).resolve().parents:
        if (parent / "shared" / "reference").is_dir():
            REFERENCE = parent / "shared" / "reference"
            break


def reference_rows(name):
    with open(REFERENCE / name) as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))
