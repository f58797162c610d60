"""Console lines from summary entries: the metric, its time, the parts, contact and clear."""

from __future__ import annotations

from sepcasadi.report.console import body_line, clearance_lines, parts_text, verdict


def test_body_line_with_the_hazard_keys():
    body = {"collision": True, "verdict": "collision", "min_clearance_m": -0.19512,
            "t_min_clearance_s": 0.8614, "parts": ["nose", "nozzle"], "t_clear_s": None,
            "contacts": [{"partner": "core", "t_s": 0.8411, "feature": "nose",
                          "partner_feature": "nozzle", "depth_m": -0.19512, "class": "core",
                          "failure": True}]}
    assert body_line("windward", body) == (
        "windward: COLLISION (min -0.1951 m at 0.861 s, nose vs core nozzle); "
        "not clear by t_final; hits the core at 0.841 s (nose vs core nozzle, depth -0.195 m; "
        "a failure)")


def test_body_line_names_the_partner_of_a_pair_contact():
    body = {"collision": False, "verdict": "clear", "min_clearance_m": 0.1888,
            "t_min_clearance_s": 0.052, "parts": ["shoulder", "cylinder"], "t_clear_s": 0.907,
            "contacts": [{"partner": "windward", "t_s": 1.268, "feature": "aft frustum",
                          "partner_feature": "nose tip", "depth_m": -0.344,
                          "class": "pair_after_clear", "failure": False,
                          "outside_aero_validity": True, "max_abs_beta_deg": 115.2}]}
    assert body_line("leeward", body) == (
        "leeward: clear of the core (min 0.1888 m at 0.052 s, shoulder vs core cylinder); "
        "clear at 0.907 s; touches windward at 1.268 s after both are clear of the core "
        "(aft frustum vs windward nose tip, depth -0.344 m; not a failure; |beta| 115 deg, "
        "outside the aero data)")


def test_body_line_clear():
    body = {"min_clearance_m": 0.2, "t_min_clearance_s": 0.5, "t_clear_s": 0.9071}
    assert body_line("b", body) == (
        "b: clear of the core (min 0.2000 m at 0.500 s); clear at 0.907 s")


def test_body_line_below_requirement():
    body = {"verdict": "below_requirement", "min_clearance_m": 0.05, "t_min_clearance_s": 0.5}
    assert body_line("b", body) == "b: BELOW REQUIREMENT (min 0.0500 m at 0.500 s)"


def test_parts_in_every_form():
    assert parts_text("aft end vs base corner") == "aft end vs base corner"
    assert parts_text({"alpha": "nose", "core": "nozzle"}) == "alpha nose vs core nozzle"
    assert parts_text(None) == ""


def test_verdict_and_pairs():
    summary = {"collision": False, "verdict": "clear", "min_clearance_m": 0.1,
               "bodies": {"a": {"min_clearance_m": 0.1, "t_min_clearance_s": 0.0}},
               "strapon_pairs_min_clearance_m": {"a.clearance.b": 1.2}}
    assert verdict(summary) == "clear, min clearance 0.1000 m"
    assert verdict({**summary, "verdict": "collision"}).startswith("COLLISION")
    assert verdict({**summary, "verdict": "below_requirement"}).startswith("BELOW REQUIREMENT")
    assert clearance_lines(summary)[-1] == "  a vs b: whole-run min clearance 1.2000 m"
