"""The parameter space of a sweep: a grid of case keys, random samples of others, and its chunks.

A sweep's points are the grid's points (one dimension per ``--vary`` key) times
``samples`` random draws of the ``--sample`` keys (the dimension ``sample``).
Draw ``s`` comes from ``numpy.random.default_rng([seed, s])``, one value per
sampled key in the order given: it depends on the seed and the sample's index
only, never on the chunk or the worker that computes it, and every grid point
sees the same draws (common random numbers: differences between grid points are
not blurred by sampling noise).

Chunks are blocks of the point dimensions (every speed of a point in one chunk),
filled from the last dimension: at most ``chunk`` points each, and each chunk
is exactly one chunk of every array of the Zarr store, so that workers never
write into the same file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from anisorotor.cases.requests import parse_vary

__all__ = ["Distribution", "parse_distribution", "parse_grid", "Space", "MAX_POINTS"]

#: the most parameter points a sweep may have (a typo in N should not plan 10^15 points)
MAX_POINTS = 10**9

_DISTRIBUTIONS = {"normal": ("MEAN", "SD"), "uniform": ("A", "B"), "lognormal": ("MU", "SIGMA")}


@dataclass(frozen=True)
class Distribution:
    """A distribution of a sampled key: ``normal(MEAN, SD)``, ``uniform(A, B)`` or ``lognormal(MU, SIGMA)``
    (``exp`` of a normal variable of mean MU and standard deviation SIGMA, numpy's convention).

    Examples
    --------
    >>> d = parse_distribution("uniform:0.2:0.4")
    >>> d.text, 0.2 <= d.draw(np.random.default_rng([1, 0])) < 0.4
    ('uniform:0.2:0.4', True)
    """

    kind: str
    a: float
    b: float

    @property
    def text(self) -> str:
        return f"{self.kind}:{self.a!r}:{self.b!r}"

    def draw(self, rng: np.random.Generator) -> float:
        if self.kind == "normal":
            return float(rng.normal(self.a, self.b))
        if self.kind == "uniform":
            return float(rng.uniform(self.a, self.b))
        return float(rng.lognormal(self.a, self.b))


def parse_distribution(text: str) -> Distribution:
    """``normal:MEAN:SD``, ``uniform:A:B`` or ``lognormal:MU:SIGMA``; ValueError naming what is wrong."""
    kind, *params = str(text).strip().split(":")
    if kind not in _DISTRIBUTIONS:
        forms = ", ".join(f"{k}:{':'.join(v)}" for k, v in _DISTRIBUTIONS.items())
        raise ValueError(f"unknown distribution {kind!r} in {text!r} (expected one of {forms})")
    names = _DISTRIBUTIONS[kind]
    if len(params) != 2:
        raise ValueError(f"{kind} takes {':'.join(names)}, got {text!r}")
    try:
        a, b = (float(p) for p in params)
    except ValueError:
        raise ValueError(f"{kind}:{':'.join(names)} needs numbers, got {text!r}") from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise ValueError(f"{kind}: needs finite numbers, got {text!r}")
    if kind == "uniform" and not a < b:
        raise ValueError(f"uniform:A:B needs A < B, got {text!r}")
    if kind != "uniform" and b < 0:
        raise ValueError(f"{kind}: {names[1]} must not be negative, got {text!r}")
    return Distribution(kind, a, b)


def parse_grid(text: str, name: str = "--vary") -> tuple[str, np.ndarray]:
    """``KEY=START:STOP:N`` -> (KEY, N equally spaced values); a ValueError naming ``name`` and what is wrong
    (the front ends' :func:`anisorotor.cases.requests.parse_vary`, the one parser of such ranges).

    Examples
    --------
    >>> parse_grid("sections.flat.anisotropy=0.2:0.4:3")
    ('sections.flat.anisotropy', array([0.2, 0.3, 0.4]))
    """
    return parse_vary(text, name)


def _chunk_shape(shape: tuple[int, ...], chunk: int) -> tuple[int, ...]:
    """Blocks of at most ``chunk`` points, filled from the last dimension."""
    out = []
    room = max(1, int(chunk))
    for n in reversed(shape):
        c = max(1, min(n, room))
        out.append(c)
        room = room // n if c == n else 1
    return tuple(reversed(out))


@dataclass(frozen=True)
class Space:
    """Grid keys with their values, sampled keys with their distributions, and the chunking.

    Examples
    --------
    >>> sp = Space((("a", np.array([1.0, 2.0, 3.0])),), (("b", parse_distribution("normal:0:1")),), 4, 7, 5)
    >>> sp.dims, sp.shape, sp.chunk_shape, sp.n_chunks
    (('a', 'sample'), (3, 4), (1, 4), 3)
    >>> [int(s.start) for s in sp.chunk_slices(2)]
    [2, 0]
    """

    grid: tuple = ()
    sample: tuple = ()
    samples: int = 0
    seed: int = 0
    chunk: int = 1000
    chunk_shape: tuple = field(init=False)

    def __post_init__(self):
        keys = [k for k, _ in self.grid] + [k for k, _ in self.sample]
        dup = sorted({k for k in keys if keys.count(k) > 1})
        if dup:
            raise ValueError(f"{dup[0]}: varied or sampled twice (give each key once)")
        if "sample" in keys or "speed" in keys:
            raise ValueError("sample: 'sample' and 'speed' name the store's dimensions, not case keys")
        if self.sample and self.samples < 1:
            raise ValueError("--samples: sampled keys need --samples M >= 1")
        if self.samples and not self.sample:
            raise ValueError("--samples: no --sample KEY=DIST to draw")
        if not keys:
            raise ValueError("--vary: a sweep needs at least one --vary or --sample key")
        if not (isinstance(self.seed, (int, np.integer)) and self.seed >= 0):
            raise ValueError(f"--seed: must be an integer >= 0, got {self.seed}")
        if self.chunk < 1:
            raise ValueError(f"--chunk: must be at least 1 point, got {self.chunk}")
        if self.n_points > MAX_POINTS:
            raise ValueError(f"--vary: {self.n_points} points is more than {MAX_POINTS}")
        object.__setattr__(self, "chunk_shape", _chunk_shape(self.shape, self.chunk))

    @property
    def dims(self) -> tuple[str, ...]:
        return tuple(k for k, _ in self.grid) + (("sample",) if self.samples else ())

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(v.size for _, v in self.grid) + ((self.samples,) if self.samples else ())

    @property
    def n_points(self) -> int:
        return math.prod(self.shape)

    @property
    def blocks(self) -> tuple[int, ...]:
        """Chunks along each point dimension."""
        return tuple(-(-n // c) for n, c in zip(self.shape, self.chunk_shape))

    @property
    def n_chunks(self) -> int:
        return math.prod(self.blocks)

    def chunk_slices(self, k: int) -> tuple[slice, ...]:
        """The block of chunk ``k`` (C order over the blocks), one slice per point dimension."""
        idx = np.unravel_index(int(k), self.blocks)
        return tuple(slice(int(i) * c, min((int(i) + 1) * c, n)) for i, c, n in zip(idx, self.chunk_shape, self.shape))

    def draws(self, s: int) -> dict[str, float]:
        """The sampled keys' values of sample ``s``: from the seed and ``s`` alone."""
        rng = np.random.default_rng([int(self.seed), int(s)])
        return {k: d.draw(rng) for k, d in self.sample}

    def point_values(self, index: tuple[int, ...]) -> dict[str, float]:
        """Every key's value at the point of multi-index ``index`` (over :attr:`dims`)."""
        values = {k: float(v[i]) for (k, v), i in zip(self.grid, index)}
        if self.samples:
            values.update(self.draws(index[-1]))
        return values

    def describe(self) -> dict:
        """The space as plain data (stored with the sweep, compared on --resume)."""
        return {"vary": {k: [float(x) for x in v] for k, v in self.grid},
                "sample": {k: d.text for k, d in self.sample}, "samples": int(self.samples),
                "seed": int(self.seed), "chunk": int(self.chunk)}
