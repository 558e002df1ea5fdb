"""The one stability API (anisorotor.stability, anisorotor.chart): the command line's numbers through the
library call, Hill against Floquet on the same tongues, and refusals that name the option.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import cli_inprocess
import anisorotor as ar
from anisorotor.analysis.stability import EigenMethod, FloquetMethod, HillMethod, as_method
from anisorotor.cases.files import case_builder


def _cli(*argv) -> dict:
    # in-process (tests/cli_inprocess.py): the command line's parsing and output, without a second interpreter
    out = cli_inprocess.run("stability", *argv, "--json")
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


@pytest.mark.parametrize("case, lo, hi, method", [("model3", 0.0, 400.0, "eigen"),
                                                   ("flexible3-mu03", 26.13, 261.28, "floquet")])
def test_the_library_call_gives_the_command_lines_intervals(case, lo, hi, method):
    """The CLI parses and calls stability(); from Python the same call gives the same intervals, by the
    method "auto" picks (eigenvalues for model 3, time-invariant in the fixed frame; Floquet for the rotor on
    anisotropic bearings)."""
    res = ar.stability(ar.load_case(case), lo, hi)
    cli = _cli(case, "--from", str(lo), "--to", str(hi))
    assert res.method == cli["method"] == method
    np.testing.assert_array_equal(np.array(res.unstable), np.array(cli["unstable"]))
    assert res.to_dict()["unstable"] == cli["unstable"]


def test_hill_boundaries_agree_with_floquets():
    """flexible3-mu03 between 85 and 100 rad/s (three tongues of Fig. 2.16, two gaps): the boundaries from Hill's
    infinite determinant and from the monodromy matrix, each root-found to 1e-10, agree within 1e-4 relative."""
    rotor = ar.load_case("flexible3-mu03")
    fl = ar.stability(rotor, 85.0, 100.0, FloquetMethod(grid=61, rtol=1e-10))
    hl = ar.stability(rotor, 85.0, 100.0, HillMethod(grid=61, rtol=1e-10))
    assert (fl.method, hl.method) == ("floquet", "hill")
    assert len(fl.unstable) == len(hl.unstable) == 3
    np.testing.assert_allclose(np.array(hl.unstable), np.array(fl.unstable), rtol=1e-4)


def test_a_method_refuses_what_it_does_not_take():
    with pytest.raises(ValueError, match=r"^resolution: only the Floquet and Hill methods take it, not eigen"):
        as_method("eigen", resolution=1e-3)
    with pytest.raises(ValueError, match=r"^reduce: Hill's method does not reduce"):
        as_method("hill", reduce=False)
    with pytest.raises(ValueError, match=r"^grid: need at least 3 speeds"):
        EigenMethod(grid=2)
    with pytest.raises(ValueError, match=r"^grid: give it to the method object"):
        as_method(FloquetMethod(), grid=11)
    with pytest.raises(ValueError, match=r"^method: expected auto, eigen, floquet, hill"):
        as_method("monodromy")
    with pytest.raises(ValueError, match=r"^speed range"):
        ar.stability(ar.load_case("model3"), 10.0, 5.0)


def test_auto_resolves_per_rotor_and_options_follow_the_choice():
    """"auto" with options: they go to the method it picks, and are refused where that method has none."""
    assert as_method("auto", [ar.load_case("model3")], grid=11) == EigenMethod(grid=11)
    assert as_method("auto", [ar.load_case("flexible3-mu03")], grid=11) == FloquetMethod(grid=11)
    with pytest.raises(ValueError, match="^resolution:"):
        ar.stability(ar.load_case("model3"), 0.0, 400.0, resolution=1e-3)


def test_chart_takes_the_method_that_one_value_needs():
    """A chart of the anisotropy from 0 (a round shaft: time-invariant) to 0.3 takes the periodic route for
    every row as soon as one value's rotor has no time-invariant frame."""
    key = "sections.flat.anisotropy"
    build = case_builder("flexible3-mu03", key)
    ch = ar.chart(build, key, [0.0, 0.3], np.linspace(0.9, 1.1, 5), normalized=True)
    assert ch.method == "floquet" and ch.unstable.shape == (2, 5)
    assert not ch.unstable[0].any() and ch.unstable[1].any()  # the round shaft is stable; mu = 0.3 is not
    with pytest.raises(ValueError, match="^grid: a chart's speeds are given"):
        ar.chart(build, key, [0.3], np.linspace(0.9, 1.1, 5), normalized=True, grid=5)
    with pytest.raises(ValueError, match="^chart_cells: only a chart"):
        ar.stability(ar.load_case("model3"), 0.0, 400.0, EigenMethod(chart_cells="eigen"))
