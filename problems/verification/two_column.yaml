# The paper configuration (its inferred reading: slopes through both Table 1
# columns, zero intercept) with the linear fit ending at the edge of the test
# data (the 1.2-4 deg sideslip span) instead of the paper's 12 deg: beyond it
# the large-angle join takes over. This is the form an earlier version of this
# package ran as its paper configuration, and the large-angle-join entry of
# `heuristic`'s assumption ledger. Kept for the tests of the study machinery
# that need a run whose clearance grows through the analysis window.
base: ../paper_4deg.yaml
name: verification_two_column
description: >-
  Paper configuration, inferred reading, linear fit only over the span of the
  two test sideslips.
strapons:
  leeward:
    aero:
      free_body: {two_column_fit: {fitted_range_deg: null}}
  windward:
    aero:
      free_body: {two_column_fit: {fitted_range_deg: null}}
