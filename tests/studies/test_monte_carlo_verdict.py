"""The Monte Carlo's one verdict (studies.monte_carlo_verdict.judge) on hand-made chunks.

Expected classes are written from the rules (README "One verdict",
runtime.verdict's docstring), case by case, not computed by the code under test.
"""

from __future__ import annotations

import numpy as np
import pytest

from sepcasadi.model.model import VerdictRules
from sepcasadi.studies.monte_carlo_stats import monte_carlo_stats
from sepcasadi.studies.monte_carlo_verdict import FAILURE_CLASSES, judge

NAN = np.nan
S = ("leeward", "windward")
PAIRS = ((0, 1),)
# rows: 0 nothing; 1 windward hits the core at 0.8 s; 2 the pair touches at 0.5 s while
# windward is not clear (0.9 s); 3 the pair touches at 1.27 s after both are clear
# (0.91, 0.90); 4 as 3 but windward never clear; 5 no contact, leeward 0.05 m (below a
# 0.1 m requirement); 6 failed integration; 7 pair after clear at 1.2 s, then windward
# hits the core at 1.3 s
T_CORE = np.array([[NAN, NAN], [NAN, 0.8], [NAN, NAN], [NAN, NAN], [NAN, NAN], [NAN, NAN],
                   [NAN, NAN], [NAN, 1.3]])
T_PAIR = np.array([[NAN], [NAN], [0.5], [1.27], [1.27], [NAN], [NAN], [1.2]])
T_CLEAR = np.array([[0.9, 0.9], [0.9, 0.9], [0.4, 0.9], [0.91, 0.90], [0.91, NAN],
                    [0.9, 0.9], [NAN, NAN], [0.9, 0.9]])
CLEAR = np.array([[0.2, 0.2], [0.2, -0.3], [0.2, 0.2], [0.2, 0.2], [0.2, 0.2], [0.05, 0.2],
                  [NAN, NAN], [0.2, 0.2]])
FAILED = np.array([False] * 6 + [True, False])


def _judge(pair_contact: str = "report", requirement_m: float = 0.1):
    return judge(T_CORE, T_PAIR, T_CLEAR, CLEAR, FAILED, PAIRS, S,
                 VerdictRules(pair_contact=pair_contact), requirement_m)


def test_each_case_gets_the_class_the_rules_give():
    v = _judge()
    assert list(v.failure_class) == ["none", "core", "pair_before_clear", "none",
                                     "pair_before_clear", "requirement", "failed", "core"]
    assert list(v.pair_class[:, 0]) == ["", "", "pair_before_clear", "pair_after_clear",
                                        "pair_before_clear", "", "", "pair_after_clear"]
    np.testing.assert_array_equal(v.collision, [[False, False], [False, True], [True, True],
                                                [False, False], [True, True], [False, False],
                                                [False, False], [False, True]])
    assert list(v.verdict) == ["clear", "collision", "collision", "clear", "collision",
                               "below_requirement", "failed", "collision"]
    assert list(v.pair_after_clear) == [False, False, False, True, False, False, False, True]


def test_first_contact_names_its_partner():
    v = _judge()
    assert list(v.partner[:, 0]) == ["", "", "windward", "windward", "windward", "", "",
                                     "windward"]
    assert list(v.partner[:, 1]) == ["", "core", "leeward", "leeward", "leeward", "", "",
                                     "leeward"]
    assert v.t_contact[7, 1] == 1.2 and v.t_contact[1, 1] == 0.8
    assert np.isnan(v.t_contact[0]).all()


def test_pair_after_clear_is_a_failure_only_when_the_problem_says_so():
    v = _judge("failure")
    assert v.failure_class[3] == "pair_after_clear"
    assert v.collision[3].all()
    assert v.failure_class[7] == "pair_after_clear"  # 1.2 s, before the core contact at 1.3 s
    assert list(v.strapon_class[7]) == ["pair_after_clear", "pair_after_clear"]
    assert list(_judge().strapon_class[7]) == ["none", "core"]


@pytest.mark.parametrize("pair_contact", ["report", "failure"])
def test_failures_by_class_sum_to_the_failures(pair_contact):
    v = _judge(pair_contact)
    st = monte_carlo_stats(("x",), np.arange(8.0)[:, None], np.min(CLEAR, axis=1), v, S)
    assert sum(c.count for c in st.failures_by_class.values()) == st.collisions
    assert set(st.failures_by_class) == set(FAILURE_CLASSES)
    assert st.collisions == (7 if pair_contact == "failure" else 6)  # row 6 failed
    assert st.pair_after_clear == 2 and st.pair_after_clear_by_strapon == {"leeward": 2,
                                                                           "windward": 2}
    assert st.failures_by_class_by_strapon["windward"]["core"] == (
        1 if pair_contact == "failure" else 2)
    lo, hi = st.failures_by_class["core"].ci95
    assert lo < st.failures_by_class["core"].p < hi
