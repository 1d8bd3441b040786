"""examples/hard_spheres_mixture.py: its theory, its CSV and its figure (the DSMC runs are the
script's; the committed CSV's theory columns must be what the theory gives today)."""

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


def load_example():
    spec = importlib.util.spec_from_file_location("hard_spheres_mixture",
                                                  ROOT / "examples" / "hard_spheres_mixture.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    return example


def test_the_committed_points_carry_todays_theory():
    example = load_example()
    rows = np.genfromtxt(ROOT / "docs" / "figures" / "hard_spheres_mixture.csv", names=True,
                         delimiter=",")
    assert rows.dtype.names == example.COLUMNS
    assert len(rows) == len(example.MASS_RATIOS) * len(example.R_POINTS)
    for row in rows[::4]:
        theory = example.theory(float(row["r"]), float(row["mass_ratio"]))
        for key, value in theory.items():
            assert row[key] == pytest.approx(value, rel=1e-5, abs=1e-6), key
    assert np.all(rows["violations"] == 0)
    assert np.all((rows["ratio_error"] > 0) & (rows["a2_1_error"] > 0))


def test_the_figure_draws_lines_and_points():
    example = load_example()
    example.R_LINE = np.array([0.5, 0.9, 1.0])
    lines = example.curves()
    assert lines["ratio_sonine_4"][-1] == pytest.approx(1, rel=1e-10)  # elastic: equipartition
    assert lines["a2_2_sonine_10"][-1] == pytest.approx(0, abs=1e-12)
    rows = [{"mass_ratio": m, "r": r, "seed": 0, "ratio": 0.5, "ratio_error": 0.01, "a2_1": 0.0,
             "a2_1_error": 0.01, "a2_2": 0.01, "a2_2_error": 0.01, "acceptance": 0.2,
             "violations": 0, **example.theory(r, m)}
            for m in example.MASS_RATIOS for r in (0.5, 0.9)]
    figure = example.figure(lines, rows)
    assert len(figure.axes) == 3
    text = example.csv_text(rows)
    assert text.splitlines()[0] == ",".join(example.COLUMNS) and len(text.splitlines()) == 5
    assert math.isclose(float(text.splitlines()[1].split(",")[3]), 0.5)


def test_the_docs_say_what_the_points_show():
    """README.md and the API page quote the committed CSV: T1/T2 within 0.41 % of the first
    Sonine approximation (above it by 0.3-0.4 %, 3.2-4.5 error bars, at m2/m1 = 4,
    r = 0.8-0.9, below it by 0.3-0.4 %, 2.8-5.3 error bars, at r = 0.1-0.2), up to 1.2 %
    above the Maxwellian one; error bars 0.05-0.13 %; a_2 off by at most 0.0037 (13 error
    bars) at r >= 0.8 and up to 14 % at r <= 0.4; the point m2/m1 = 4, r = 0.1."""
    rows = np.genfromtxt(ROOT / "docs" / "figures" / "hard_spheres_mixture.csv", names=True,
                         delimiter=",")
    assert np.abs(rows["ratio"] / rows["ratio_sonine"] - 1).max() < 0.0041
    four = rows[rows["mass_ratio"] == 4]
    for side, chosen in ((1, four[four["r"] >= 0.8]), (-1, four[four["r"] <= 0.2])):
        excess = side * (chosen["ratio"] / chosen["ratio_sonine"] - 1)
        z = side * (chosen["ratio"] - chosen["ratio_sonine"]) / chosen["ratio_error"]
        assert len(chosen) == 2 and np.all((0.003 < excess) & (excess < 0.0041)), excess
        assert np.all((2.75 < z) & (z < 5.35)), z
    assert 0.0115 < (rows["ratio"] / rows["ratio_maxwellian"] - 1).max() < 0.0125
    assert np.all((0.0005 <= rows["ratio_error"] / rows["ratio"])
                  & (rows["ratio_error"] / rows["ratio"] < 0.00135))
    moderate, strong = rows[rows["r"] >= 0.8], rows[rows["r"] <= 0.4]
    for species in ("a2_1", "a2_2"):
        assert np.abs(moderate[species] - moderate[f"{species}_sonine"]).max() < 0.0037
        assert (np.abs(moderate[species] - moderate[f"{species}_sonine"])
                / moderate[f"{species}_error"]).max() < 13.5
        assert np.abs(strong[species] / strong[f"{species}_sonine"] - 1).max() < 0.145
    point = rows[(rows["mass_ratio"] == 4) & (rows["r"] == 0.1)][0]
    quoted = "0.1309 +- 0.0012 against 0.1509"
    assert quoted == (f"{point['a2_2']:.4f} +- {point['a2_2_error']:.4f} against "
                      f"{point['a2_2_sonine']:.4f}")
    for page in (ROOT / "README.md", ROOT / "docs" / "api" / "theory.rst"):
        text = " ".join(page.read_text(encoding="utf-8").split())
        assert quoted.replace("+-", "±" if page.suffix == ".rst" else "+-") in text, page
