"""reliability.demonstration (issue 17's statistics) against closed forms and worked figures.

References: the zero-failure test of Yoo et al. 2020, Eq. (7); the binomial lower confidence
bound on reliability (Clopper-Pearson; e.g. NIST/SEMATECH e-Handbook of Statistical Methods,
8.3.1.2 and 7.2.4.1), checked here by its own defining sum; the Weibayes relation (Abernethy,
The New Weibull Handbook, 5th ed., ch. 6: sum t^beta >= B^beta ln(1 - CL) / ln(1 - p)); and
issue 17's figure: n = 1, r = 0, beta = 1.5, CL = 90 %: a gearbox at 3x its rated life passes
64 % of the time.
"""

import numpy as np
import pytest
from scipy.special import comb

from reliability import demonstration as dm
from reliability.testplan import zero_failure_test_time_h

B10, P, CL = 6000.0, 0.10, 0.90


@pytest.mark.parametrize("n", [1, 2, 3, 10])
@pytest.mark.parametrize("beta", [1.1, 1.5, 3.0])
def test_r0_is_eq7_exactly(n, beta):
    assert dm.demonstration_time_h(B10, P, beta, CL, n, 0) == pytest.approx(
        zero_failure_test_time_h(B10, P, beta, CL, n), rel=1e-12)


def test_r0_figure_of_the_docs():
    assert round(float(dm.demonstration_time_h(B10, P, 1.5, CL, 1))) == 46900


@pytest.mark.parametrize("n, r", [(10, 1), (5, 2), (20, 3), (3, 1)])
def test_unreliability_solves_the_binomial_sum(n, r):
    """P(X <= r | n, F) = 1 - CL at the F the demonstration runs to (the defining sum)."""
    F = dm.unreliability_at_test(n, r, CL)
    R = 1 - F
    s = sum(comb(n, i) * F ** i * R ** (n - i) for i in range(r + 1))
    assert s == pytest.approx(1 - CL, rel=1e-9)


def test_binomial_table_value():
    """n = 10, one failure, 90 %: lower reliability bound 0.663 (binomial tables)."""
    assert 1 - dm.unreliability_at_test(10, 1, CL) == pytest.approx(0.6632, abs=5e-4)


def test_failures_allowed_need_longer_and_chi2_falls_short_for_few_units():
    t0 = dm.demonstration_time_h(B10, P, 1.5, CL, 3, 0)
    t1 = dm.demonstration_time_h(B10, P, 1.5, CL, 3, 1)
    assert t1 > t0
    assert dm.chi2_time_h(B10, P, 1.5, CL, 3, 0) == pytest.approx(t0, rel=1e-12)
    assert dm.chi2_time_h(B10, P, 1.5, CL, 3, 1) / t1 == pytest.approx(0.858, abs=1e-3)
    many = dm.demonstration_time_h(B10, P, 1.5, CL, 100, 1)
    assert dm.chi2_time_h(B10, P, 1.5, CL, 100, 1) / many == pytest.approx(1, abs=5e-3)


@pytest.mark.parametrize("n, r", [(1, 1), (2, 2), (2, -1), (0, 0)])
def test_bad_counts_name_the_field(n, r):
    with pytest.raises(ValueError, match=r"^(r|n): "):
        dm.demonstration_time_h(B10, P, 1.5, CL, n, r)


def test_pass_probability_at_rated_life_is_one_minus_cl_and_the_issue_figure():
    T = float(dm.demonstration_time_h(B10, P, 1.5, CL, 1))
    k = np.array([1.0, 3.0])
    pp = dm.pass_probability(T, B10, P, 1.5, 1, 0, k)
    assert pp[0] == pytest.approx(1 - CL, rel=1e-12)
    assert pp[1] == pytest.approx(0.642, abs=1e-3)
    T3 = float(dm.demonstration_time_h(B10, P, 1.5, CL, 3, 1))
    assert dm.pass_probability(T3, B10, P, 1.5, 3, 1, [1.0])[0] == pytest.approx(1 - CL)
    ks = np.geomspace(0.5, 10, 30)
    assert np.all(np.diff(dm.pass_probability(T3, B10, P, 1.5, 3, 1, ks)) > 0)


def test_conservative_beta_is_computed_not_assumed():
    few = dm.beta_range_times_h(B10, P, 1.2, 1.5, 2.0, CL, 1)
    assert few.beta_conservative == 1.2 and few.T_conservative_h == few.T_lo_h > few.T_hi_h
    many = dm.beta_range_times_h(B10, P, 1.2, 1.5, 2.0, CL, 100)  # T_n below the B-life
    assert many.beta_conservative == 2.0 and many.T_conservative_h == many.T_hi_h > many.T_lo_h
    with pytest.raises(ValueError, match="^weibull_beta_range: "):
        dm.beta_range_times_h(B10, P, 1.6, 1.5, 2.0, CL, 1)


def test_weibayes_prior_shortens_the_plan():
    T = float(dm.demonstration_time_h(B10, P, 1.5, CL, 2))
    assert dm.remaining_time_h(B10, P, 1.5, CL, 2) == pytest.approx(T, rel=1e-12)
    with_prior = dm.remaining_time_h(B10, P, 1.5, CL, 2, [(2, 2000.0)])
    assert 0 < with_prior < T
    # sum n t^beta + prior = the requirement
    need = B10 ** 1.5 * np.log(1 - CL) / np.log(1 - P)
    assert 2 * with_prior ** 1.5 + 2 * 2000.0 ** 1.5 == pytest.approx(need, rel=1e-12)
    assert dm.remaining_time_h(B10, P, 1.5, CL, 2, [(1, 1e6)]) == 0.0
