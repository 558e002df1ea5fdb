"""The seed's published tables, shipped with the package.

The CSV files under ``reference/`` hold the values Malta (2009) publishes for the rigid-bearing
rotors (Tables 2.2-2.4, C.1-C.5). They are the one copy: the reproduction report and the tests
both read them through :func:`reference_rows`. Lines starting with ``#`` are comments.

>>> rows = reference_rows("single_disk_rigid.csv")
>>> rows[0]["model"], rows[0]["mu_w"], rows[0]["omega1"]
('1', '0.2', '122.40')
>>> sorted(reference_tables())
['single_disk_rigid.csv', 'twisted_two_disk_rigid.csv', 'two_disk_rigid.csv']
"""

from __future__ import annotations

import csv
from importlib.resources import files

__all__ = ["reference_rows", "reference_tables"]

_REFERENCE = files(__name__) / "reference"


def reference_tables() -> list[str]:
    """The names of the shipped reference tables (``*.csv``)."""
    return sorted(p.name for p in _REFERENCE.iterdir() if p.name.endswith(".csv"))


def reference_rows(name: str) -> list[dict[str, str]]:
    """The rows of the reference table ``name`` (for example ``"two_disk_rigid.csv"``) as dicts.

    Keys are the column names of the header; values are the cells as strings (an empty string
    where the seed gives no value). Comment lines (``#``) are skipped.
    """
    text = (_REFERENCE / name).read_text(encoding="utf-8")
    return list(csv.DictReader(line for line in text.splitlines() if not line.startswith("#")))
