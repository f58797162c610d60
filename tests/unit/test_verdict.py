"""The verdict's classification rules (runtime/verdict.py), vectorised, on hand-made times."""

from __future__ import annotations

import numpy as np

from sepcasadi.model.model import VerdictRules
from sepcasadi.runtime import verdict as v


def test_pair_contact_is_before_clear_while_either_is_not_clear():
    # contact time, t_clear of a, t_clear of b -> before?
    cases = [(1.0, 0.9, 0.95, False),   # both clear before the contact
             (1.0, 0.9, 1.1, True),     # b clears after it
             (1.0, 1.2, 0.5, True),     # a clears after it
             (1.0, None, 0.5, True),    # a never clear
             (1.0, np.nan, np.nan, True),
             (1.0, 1.0, 1.0, False)]    # touching at the very moment both are clear
    t, a, b, want = zip(*cases, strict=True)
    got = v.pair_before_clear(np.array(t), np.array(a, dtype=float), np.array(b, dtype=float))
    np.testing.assert_array_equal(got, want)
    assert list(v.pair_class(t, a, b)) == [
        v.PAIR_BEFORE_CLEAR if w else v.PAIR_AFTER_CLEAR for w in want]
    assert bool(v.pair_before_clear(1.0, None, 0.2)) is True  # scalar call, None allowed


def test_failure_classes_follow_the_pair_contact_rule():
    classes = [v.CORE_CONTACT, v.PAIR_BEFORE_CLEAR, v.PAIR_AFTER_CLEAR]
    np.testing.assert_array_equal(v.failure_mask(classes, VerdictRules()), [True, True, False])
    np.testing.assert_array_equal(
        v.failure_mask(classes, VerdictRules(pair_contact="failure")), [True, True, True])


def test_verdict_words():
    got = v.verdict_words([True, False, False, False], [0.5, 0.05, 0.2, -0.1], 0.1)
    assert list(got) == [v.COLLISION, v.BELOW_REQUIREMENT, v.CLEAR, v.BELOW_REQUIREMENT]
