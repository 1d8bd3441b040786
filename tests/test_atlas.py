"""granmix atlas: every entry's theory check at --quick size, the report's structure, the CLI.

The theory checks are fast (the whole set ~5 s) and run in the default suite, and so
does one quick simulation check per hard-sphere or cooling-mixture entry (seconds
each, fixed seed); the Maxwell simulation checks of the older entries and the CLI end
to end run behind the integration marker, the full atlas behind the slow marker.
"""

from __future__ import annotations

import json
import math
from fractions import Fraction as F
from html.parser import HTMLParser

import pytest

from granmix import Model, theory
from granmix.atlas import ENTRIES, VERDICTS, AtlasOptions, Check, entry, run_atlas
from granmix.atlas.entries import (POWER_LAW_UNDECIDED, critical_tracer_mass, one_species_tail_equation,
                                   santos_a2)
from granmix.atlas.run import render_html, render_markdown
from granmix.cli import main
from granmix.errors import OutputError

QUICK = AtlasOptions(quick=True, seed=7)

#: the entries whose theory in granmix is an approximation (hard spheres)
APPROXIMATE = {"haff_hard_spheres", "vne1998_a2", "gd1999_hcs_temperature_ratio", "white_noise_mixture",
               "kg2014_ou_bath_mixture"}


def test_every_entry_is_complete_and_its_key_unique():
    keys = [e.key for e in ENTRIES]
    assert len(set(keys)) == len(keys) >= 12
    assert APPROXIMATE < set(keys)
    for e in ENTRIES:
        assert e.citation and e.published and e.title and callable(e.theory)
        assert entry(e.key) is e
    with pytest.raises(KeyError, match="no atlas entry"):
        entry("nonexistent")


def test_a_check_refuses_an_unknown_verdict():
    with pytest.raises(ValueError, match="verdict"):
        Check("plausible", "")


@pytest.mark.parametrize("key", [e.key for e in ENTRIES])
def test_each_entry_s_theory_is_confirmed(key):
    """Every entry's theory agrees with the published result: exactly where granmix's theory is
    exact, and as the same approximation (printed closed forms, exact limits) for hard spheres,
    labelled approximate."""
    check = entry(key).theory(QUICK)
    assert check.verdict == "confirmed", check.summary
    assert check.rows
    assert check.exact == (key not in APPROXIMATE)


def test_the_power_law_tails_entry_s_simulation_is_undecided_with_the_reason():
    check = entry("imm_power_law_tails").simulation(QUICK)
    assert check.verdict == "undecided" and check.summary == POWER_LAW_UNDECIDED


def test_the_1d_cooling_state_s_shape_is_confirmed_in_units_of_its_bulk():
    """Quick size: 8 replicas; the shape (three fractions and the tail's slope) within 4 SE."""
    check = entry("bmp2002_hcs_1d").simulation(QUICK)
    assert check.verdict == "confirmed", check.summary
    assert len(check.rows) == 4 and check.deviation <= 4.0
    assert all(abs(row["deviation (SE)"]) <= 4.0 for row in check.rows)


def test_the_tail_equation_has_its_exact_limits():
    """lambda(2) = 0 (energy normalised) for every r and d; d = 1: root p = 3 for every r."""
    for d in (1, 2, 3):
        for r in (0.0, 0.3, 0.9):
            assert abs(one_species_tail_equation(2.0, r, d)) < 1e-14
    for r in (0.0, 0.5, 0.9):
        assert abs(one_species_tail_equation(3.0, r, 1)) < 1e-14
    # the elastic limit has no tail: lambda stays positive
    assert all(one_species_tail_equation(p, 1.0, 3) > -1e-14 for p in (4.0, 10.0, 40.0))


def test_santos_a2_vanishes_elastically_and_matches_the_hierarchy():
    assert santos_a2(F(1), 3) == 0
    model = Model.one_species(r=F(1, 3), friction=0, noise=0, tau_c=1, dimension=2)
    c = theory.cooling_moments(model, 4, arithmetic="exact")[0]
    assert F(2, 4) * c[4] / c[2] ** 2 - 1 == santos_a2(F(1, 3), 2)


def test_the_critical_tracer_mass_limits():
    assert critical_tracer_mass(0.0, 0.0) == pytest.approx(1 + math.sqrt(2), rel=1e-14)
    assert critical_tracer_mass(1.0, 0.5) == math.inf
    assert critical_tracer_mass(1.0 - 1e-6, 1.0) > 1e6


class _Structure(HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags: list[str] = []
        self.ids: list[str] = []
        self.external: list[str] = []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        attrs = dict(attrs)
        if "id" in attrs:
            self.ids.append(attrs["id"])
        for name in ("src", "href"):
            if attrs.get(name):
                self.external.append(attrs[name])


def _fake_results() -> dict:
    rows = [{"x": 1.0, "y": "<b>"}]
    check = {"verdict": "confirmed", "summary": "a < b", "exact": True, "deviation": 0.0, "rows": rows,
             "seconds": 0.0}
    return {"title": "granmix atlas", "parameters": {"quick": True, "seed": 1}, "seed": 1,
            "provenance": {"granmix_version": "0", "created": "now"}, "seconds": 1.0, "failures": [],
            "entries": [{"key": e.key, "title": e.title, "citation": e.citation, "published": e.published,
                         "note": e.note, "theory": check,
                         "simulation": {**check, "verdict": "undecided", "rows": []}} for e in ENTRIES]}


def test_the_report_has_a_summary_and_one_section_per_entry_with_citation_and_verdicts():
    results = _fake_results()
    page = render_html(results)
    parser = _Structure()
    parser.feed(page)
    assert parser.external == []  # self-contained
    assert parser.ids == [e.key for e in ENTRIES]
    assert parser.tags.count("h2") == len(ENTRIES)
    assert "&lt;b&gt;" in page and "a &lt; b" in page  # escaped
    for e in ENTRIES:
        assert e.citation.split(",")[0].replace("&", "&amp;") in page
    md = render_markdown(results)
    results["entries"][0]["theory"]["rows"] = [{"|f|": 1.0}]
    assert "| \\|f\\| |" in render_markdown(results)  # a | inside a cell is escaped
    assert md.count("\n## ") == len(ENTRIES)
    assert md.count("**theory: confirmed**") == len(ENTRIES)
    assert md.count("**simulation: undecided**") == len(ENTRIES)


def test_a_non_empty_directory_is_refused_before_any_work(tmp_path):
    (tmp_path / "old.txt").write_text("x")
    with pytest.raises(OutputError, match="holds 1 file"):
        run_atlas(tmp_path, options=QUICK)
    assert main(["atlas", "--out", str(tmp_path), "--quick"]) == 2


def test_a_negative_seed_is_a_one_line_error(tmp_path, capsys):
    assert main(["atlas", "--out", str(tmp_path / "new"), "--seed", "-1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--seed -1" in err
    assert not (tmp_path / "new").exists()


def test_a_failing_check_is_recorded_and_the_others_still_run(tmp_path):
    def broken(options):
        raise RuntimeError("boom")

    from dataclasses import replace

    # theory only (simulation=None): the point is the failure's record, not the simulation
    entries = (replace(ENTRIES[2], theory=broken, simulation=None),
               replace(ENTRIES[2], simulation=None))
    results = run_atlas(tmp_path / "out", options=QUICK, entries=entries)
    assert results["failures"] == [f"{ENTRIES[2].key} theory"]
    assert results["entries"][0]["theory"]["summary"].startswith("FAILED: RuntimeError: boom")
    assert results["entries"][1]["theory"]["verdict"] == "confirmed"


@pytest.mark.integration
def test_the_cli_writes_the_whole_quick_atlas(tmp_path, capsys):
    out = tmp_path / "atlas"
    assert main(["atlas", "--out", str(out), "--quick", "--seed", "11"]) == 0
    assert f"granmix atlas: {len(ENTRIES)} entries" in capsys.readouterr().out
    assert sorted(p.name for p in out.iterdir()) == ["a2_one_species.png", "haff_law.png",
                                                     "hcs_temperature_ratio.png", "report.html",
                                                     "report.md", "results.json"]
    results = json.loads((out / "results.json").read_text())
    assert results["seed"] == 11 and results["parameters"] == {"quick": True, "seed": 11}
    assert results["provenance"]["granmix_version"]
    assert results["failures"] == []
    for e in results["entries"]:
        assert e["theory"]["verdict"] == "confirmed", e["key"]
        assert e["simulation"]["verdict"] in VERDICTS
    simulated = {e["key"]: e["simulation"] for e in results["entries"]
                 if e["simulation"]["verdict"] != "undecided"}
    assert set(simulated) == {"white_noise_exponential_tail", "mp2002_driven_mixture", "santos2003_a2",
                              "bk2002_tracer_transition", "mp2002_cooling_mixture_1d",
                              "bmp2002_hcs_1d"} | APPROXIMATE
    for key, check in simulated.items():
        if key in APPROXIMATE:  # the DSMC measures the approximation's error
            assert check["verdict"] in ("confirmed", "approximate") and not check["exact"], key
        else:
            assert check["verdict"] == "confirmed", check["summary"]
            assert all(abs(row["deviation (SE)"]) <= 4 for row in check["rows"])
    # the same seed gives the same numbers
    again = tmp_path / "again"
    assert main(["atlas", "--out", str(again), "--quick", "--seed", "11", "--quiet"]) == 0
    second = json.loads((again / "results.json").read_text())
    assert [e["simulation"]["rows"] for e in second["entries"]] == [e["simulation"]["rows"] for e in results["entries"]]
    # --force overwrites
    assert main(["atlas", "--out", str(out), "--quick", "--force", "--quiet"]) == 0


@pytest.mark.slow
def test_the_full_atlas_confirms_every_simulated_entry(tmp_path):
    """The full sizes (Maxwell: 50 000 particles, 1000 relaxation times; DSMC: 20 000 particles,
    400 collisions per particle): 70-92 s of CPU, 71-99 s wall on the shared 2 cores
    (2026-12-20, depending on the load). The hard-sphere entries' verdicts at seed 2002
    (per-particle DSMC bounds, the bath margin of 7 standard deviations): Haff confirmed
    (every value within 1.9 SE of the first Sonine rate), a_2 and the HCS, white-noise and
    OU-bath ratios approximate (deviations up to 0.028, 1.0 %, 1.6 % and 0.4 %; the OU bath
    at r = 0.9 4.7 SE below the Maxwellian approximation, 2.0 below the first Sonine)."""
    results = run_atlas(tmp_path / "full", options=AtlasOptions(quick=False, seed=2002))
    assert results["failures"] == []
    for e in results["entries"]:
        assert e["theory"]["verdict"] == "confirmed", e["key"]
        allowed = ("confirmed", "approximate") if e["key"] in APPROXIMATE else ("confirmed", "undecided")
        assert e["simulation"]["verdict"] in allowed, e["simulation"]["summary"]


@pytest.mark.integration
def test_the_simulated_cooling_state_confirms_santos_a2():
    """d = 3, r = 0.8: a_2 and the cooling rate of the simulated cooling state within 4 errors."""
    check = entry("santos2003_a2").simulation(QUICK)
    assert check.verdict == "confirmed", check.summary
    assert {row["quantity"] for row in check.rows} == {"a_2", "Lambda tau_c"}


# --------------------------------------------------------------------------
# the hard-sphere entries and the cooling mixtures: one quick simulation check each

def _rows(check, **match):
    return [row for row in check.rows if all(row.get(k) == v for k, v in match.items())]


def test_the_1d_cooling_mixture_of_marconi_puglisi_is_confirmed_by_the_simulation():
    check = entry("mp2002_cooling_mixture_1d").simulation(QUICK)
    assert check.verdict == "confirmed" and check.exact, check.summary
    assert {row["quantity"] for row in check.rows} == {"T_1/T_2", "Lambda tau_c"}
    assert all(abs(row["deviation (SE)"]) <= 4 for row in check.rows)


def test_the_tracer_s_cooling_state_is_simulated_in_d_1_and_3():
    check = entry("bk2002_tracer_transition").simulation(QUICK)
    assert check.verdict == "confirmed", check.summary
    assert {row["d"] for row in check.rows} == {1, 3}


def test_the_derived_cooling_ratio_has_its_limits():
    from granmix.atlas.hard_spheres import maxwell_cooling_ratios

    same = Model.binary(m1=2.0, m2=2.0, p=0.3, r=0.4, friction=0, noise=0, tau_c=1)
    ratios, rate = maxwell_cooling_ratios(same)
    assert ratios == pytest.approx([1, 1], abs=1e-14)
    assert rate == pytest.approx((1 - 0.4 ** 2) / 2, rel=1e-14)  # one species: (1 - r^2)/(2d)


def test_haff_s_law_and_the_cooling_rate_against_the_dsmc():
    """Quick size, seed 7: zeta* within 4 standard errors of the first Sonine rate (d = 3, 2;
    measured -0.66 and -0.81 SE), T(t) of 8 runs on Haff's curve up to t = 100 t0 (+3.3 and
    -0.8 SE)."""
    check = entry("haff_hard_spheres").simulation(QUICK)
    assert check.verdict == "confirmed" and not check.exact, check.summary
    sonine = [row for row in check.rows if "Sonine" in row["quantity"]]
    assert len(sonine) == 2 and all(abs(row["relative difference"]) < 0.01 for row in sonine)
    assert all(abs(row["deviation (SE)"]) <= 4 for row in check.rows if "sqrt" in row["quantity"])
    (figure,) = check.figures
    assert figure["file"] == "haff_law.png" and figure["spec"]["y_log"]


def test_van_noije_ernst_a2_departs_from_the_dsmc_at_strong_inelasticity():
    """Quick size, seed 7: within 0.012 of the DSMC for r >= 0.7 everywhere; at r = 0.3 in free
    cooling the DSMC's a_2 is below the linearised first Sonine value (d = 2: 0.148 +- 0.005
    against 0.179 at this size), as Santos & Montanero found the linear estimate to fail."""
    check = entry("vne1998_a2").simulation(QUICK)
    assert check.verdict in ("confirmed", "approximate") and not check.exact
    assert len(check.rows) == 12
    assert all(abs(row["DSMC - approximation"]) < 0.012 for row in check.rows if row["r"] >= 0.7)
    strong = _rows(check, r=0.3, state="free cooling")
    assert all(row["DSMC - approximation"] < 0 for row in strong)
    assert min(row["deviation (SE)"] for row in strong) < -4
    assert check.verdict == "approximate"


@pytest.mark.parametrize("key, tolerance", [("gd1999_hcs_temperature_ratio", 0.03),
                                            ("white_noise_mixture", 0.03),
                                            ("kg2014_ou_bath_mixture", 0.03)])
def test_the_mixture_temperature_ratios_against_the_maxwellian_approximation(key, tolerance):
    """Quick size: the Maxwellian approximation within a few per cent of the DSMC's T1/T2,
    beyond the quick runs' 3 standard errors (up to 0.7 %: white noise, d = 2, r = 0.5 is
    3.4 +- 0.7 % off here, 1.56 +- 0.10 % in the full atlas); no bound violations."""
    check = entry(key).simulation(QUICK)
    assert check.verdict in ("confirmed", "approximate") and not check.exact, check.summary
    assert check.rows and all(
        abs(row["DSMC - approximation"]) < tolerance * row["approximation"]
        + 3 * row["standard error"] for row in check.rows), check.summary
    assert all(row["violations per collision"] == 0 for row in check.rows)


def test_a_check_s_figure_is_drawn_into_the_directory_and_embedded_in_the_report(tmp_path):
    from dataclasses import replace

    def with_figure(options):
        spec = {"title": "t", "x_label": "x", "y_label": "y", "x_log": True, "y_log": True,
                "lines": [{"x": [1, 10, 100], "y": [1, 0.01, 1e-4], "label": "line"}],
                "points": [{"x": [10], "y": [0.011], "error": [0.001], "label": "points"}]}
        return Check("confirmed", "drawn", rows=[{"x": 1}],
                     figures=[{"file": "f.png", "caption": "a <figure>", "spec": spec}])

    entries = (replace(ENTRIES[0], theory=with_figure, simulation=None),)
    results = run_atlas(tmp_path / "out", options=QUICK, entries=entries)
    assert results["failures"] == []
    png = (tmp_path / "out" / "f.png").read_bytes()
    assert png.startswith(b"\x89PNG")
    page = (tmp_path / "out" / "report.html").read_text()
    parser = _Structure()
    parser.feed(page)
    assert [src[:22] for src in parser.external] == ["data:image/png;base64,"]  # inline, nothing external
    assert "a &lt;figure&gt;" in page
    assert "(f.png)" in (tmp_path / "out" / "report.md").read_text()


def test_a_figure_that_cannot_be_drawn_marks_its_check_failed(tmp_path):
    from dataclasses import replace

    def broken_figure(options):
        return Check("confirmed", "numbers", rows=[{"x": 1}],
                     figures=[{"file": "g.png", "caption": "c", "spec": {"title": "t"}}])

    entries = (replace(ENTRIES[0], theory=broken_figure, simulation=None),)
    results = run_atlas(tmp_path / "out", options=QUICK, entries=entries)
    assert results["failures"] == [f"{ENTRIES[0].key} theory"]
    assert "FIGURE g.png FAILED" in results["entries"][0]["theory"]["summary"]
    assert results["entries"][0]["theory"]["rows"] == [{"x": 1}]  # the numbers are kept
