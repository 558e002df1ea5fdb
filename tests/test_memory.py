"""Memory that stays bounded however long the job: a Floquet scan of a rotor whose bearing coefficients are
tabulated over speed keeps one analysis per speed, and those analyses' phase grids must not pile up (the
journal generator's scan over 100-500 rad/s grew to 23.8 GB and was killed when every speed's grid was kept).
"""

from __future__ import annotations

import tracemalloc

import numpy as np

from anisorotor import load_case
from anisorotor.analysis import floquet
from anisorotor.analysis.floquet import prepare


def _peak(speeds) -> tuple[int, int]:
    """The peak of traced memory while the multipliers at ``speeds`` are found, and the grid bytes kept after."""
    fq = prepare(load_case("journal-generator"))
    tracemalloc.start()
    try:
        fq.multipliers(speeds, accuracy=1e-4, backend="numba")
        return tracemalloc.get_traced_memory()[1], sum(e.cached_bytes for e in fq._at.values())
    finally:
        tracemalloc.stop()


def test_tabulated_scan_peak_memory_does_not_grow_with_its_speeds():
    """Four times the speeds, the same peak within a quarter, and less than half a speed's peak more (each kept
    grid would add one speed's worth: 16 speeds, eight times as many as two threads hold at once); the grids
    kept after the scan within CACHE_BYTES.  The four speeds' peak is taken as at least one speed's for each
    thread: where the threads' speeds happen not to overlap (a loaded machine: 38 MB against 50 MB idle, with 25 MB
    a speed), four speeds peak lower than the most the threads can hold at once.  The compiled kernel throughout,
    compiled before anything is traced: the automatic route takes BLAS until the kernel is compiled, and a fresh
    cache made the peaks differ by route (the suite's order decides which test compiles it first)."""
    from anisorotor.numerics.threads import thread_count

    prepare(load_case("journal-generator")).multipliers(np.array([310.0]), accuracy=1e-4, backend="numba")
    one = _peak(np.array([310.0]))[0]  # one speed's peak
    few = max(_peak(np.linspace(300.0, 320.0, 4))[0], thread_count(4) * one)
    many, kept = _peak(np.linspace(300.0, 320.0, 16))
    assert many <= 1.25 * few, (few / 2**20, many / 2**20, one / 2**20)
    assert many < few + one / 2, (few / 2**20, many / 2**20, one / 2**20)
    assert kept <= floquet.CACHE_BYTES


def test_kept_analyses_and_tabulated_equations_are_bounded_by_what_they_hold(monkeypatch):
    """A 203-element generator's analysis of one speed holds about 200 MB (modal space, equations): keeping the
    last 64 speeds' grew a 300-320 rad/s scan to 6.4 GB before it stopped.  The analyses kept, and the
    tabulated equations kept, are bounded by the bytes they hold, not only by their count: with room for
    three analyses (and two equations) of the journal generator, ten speeds keep three (and two)."""
    from anisorotor.equations import tabulated

    fq = prepare(load_case("journal-generator"))
    one = fq.at_speed(300.0)
    monkeypatch.setattr(floquet, "CACHE_BYTES", 3 * one.held_bytes + 1)
    monkeypatch.setattr(tabulated, "_CACHE_BYTES", 2 * one.equations.nbytes + 1)
    for w in np.linspace(301.0, 310.0, 10):
        fq.at_speed(float(w))
    assert len(fq._at) == 3 and len(fq.equations._cache) == 2
    assert one.held_bytes >= one.equations.nbytes > 0


def test_the_trace_of_a_streamed_monodromy_is_made_in_its_pieces(monkeypatch):
    """The trace integral of a streamed monodromy sums its coefficients in the streamed pieces, no larger: with
    the grid limit made tiny, every piece is one step, and the trace is the one made whole.
    """
    from anisorotor.analysis import monodromy
    from anisorotor.analysis.monodromy import Floquet

    fq = Floquet(load_case("flexible3-mu03"))
    whole = fq.trace_integral(np.array([150.0]), np.array([64]))
    fq._traces.clear()
    sizes = []
    original = Floquet._coefficients

    def spy(self, n, k0, k1):
        sizes.append(k1 - k0)
        return original(self, n, k0, k1)

    monkeypatch.setattr(monodromy, "PIECE_BYTES", 3 * 2 * fq.n_state ** 2 * 8)  # a piece: one step
    monkeypatch.setattr(Floquet, "_coefficients", spy)
    pieced = fq.trace_integral(np.array([150.0]), np.array([64]))
    assert max(sizes) == 1 and sum(sizes) == 64
    assert np.allclose(pieced, whole, rtol=1e-12)


def test_a_tabulated_speed_streams_its_grids_to_the_same_multipliers(monkeypatch):
    """Each speed of a tabulated rotor streams its phase grids (no other speed can use them): no cached grid is
    made at all, and the multipliers are bit for bit those of that speed's own analysis on cached grids.
    """
    from anisorotor.analysis.monodromy import Floquet
    from anisorotor.equations import equations

    speeds = np.array([305.0, 410.0])
    eq = equations(load_case("journal-generator"))
    refs = [Floquet(eq.at_speed(w)).multipliers(speeds[i:i + 1], accuracy=1e-6) for i, w in enumerate(speeds)]

    def cached(self, n):
        raise AssertionError("a cached phase grid was made")

    monkeypatch.setattr(Floquet, "grid", cached)
    res = prepare(load_case("journal-generator")).multipliers(speeds, accuracy=1e-6)
    for i, ref in enumerate(refs):
        assert np.array_equal(res.values[i], ref.values[0]) and res.steps[i] == ref.steps[0]
