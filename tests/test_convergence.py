"""How many modes: the Galerkin convergence of the nonlinear response (fracpipe.convergence)."""
import warnings

import numpy as np
import pytest

from fracpipe import Model, Params, hb, primary
from fracpipe.convergence import confirm_by_simulation, modes_table

P = Params(alpha=0.3, u=2.0)


@pytest.fixture(scope="module")
def rows():
    return modes_table(P, (1, 2, 4, 8), primary=(150.0, (-0.4, 0.25)))


def test_one_mode_has_no_gyroscopic_coupling_and_misses_the_band(rows):
    one = rows[0]
    # one mode: the single-mode multiple scales (no gyroscopic term either) place the peak
    # where the exact one-mode response has it, to first order
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s_mms, a_mms = primary(Model(P, n_modes=1)).peak(150.0)
    assert abs(one.peak_sigma - s_mms) < 0.01 and abs(one.peak_a / a_mms - 1) < 0.05
    assert one.share == 0.0
    # and far from the converged curve: its folds lie outside the converged band of folds
    lo, hi = rows[-1].folds
    assert min(one.folds) > hi


def test_the_truncation_converges_from_two_modes_on(rows):
    two, four, eight = rows[1], rows[2], rows[3]
    for key in ("peak_sigma", "peak_a"):
        d2 = abs(getattr(two, key) - getattr(eight, key))
        d4 = abs(getattr(four, key) - getattr(eight, key))
        assert d4 < d2
    assert abs(two.peak_a / eight.peak_a - 1) < 1e-3          # amplitudes: a fraction of a per cent
    assert max(abs(a - b) for a, b in zip(two.folds, eight.folds)) < 5e-3
    assert 0.0 < eight.share < 0.1
    # the rows are the branches of hb.frequency_branch itself
    br = hb.frequency_branch(Model(P, n_modes=2), 150.0, (-0.4, 0.25), stability=False)
    w = float(Model(P).omega[0])
    assert sorted(s.Omega - w for s in br.folds) == pytest.approx(list(two.folds), abs=1e-12)


@pytest.mark.parametrize("n", [2, 8])
def test_time_integration_stays_on_the_upper_state(n):
    a_hb, a_sim = confirm_by_simulation(P, n, 150.0, -0.06)
    assert abs(a_sim / a_hb - 1) < 2e-3


def test_bad_cases_are_refused():
    with pytest.raises(ValueError, match="at least one"):
        modes_table(P, (1, 2))
    with pytest.raises(ValueError, match="primary"):
        modes_table(P, (1,), primary=150.0)
    with pytest.raises(ValueError, match="n_modes"):
        modes_table(P, (0,), primary=(150.0, (-0.4, 0.25)))
