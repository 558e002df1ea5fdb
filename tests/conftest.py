import matplotlib

matplotlib.use("Agg")

from anisorotor.data import reference_rows  # noqa: E402,F401  (the published tables, package data)
