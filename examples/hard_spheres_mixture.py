"""A binary hard-sphere mixture in its homogeneous cooling state: T_1/T_2 and a_2 per species
against r, the APPROXIMATE theory beside the exact DSMC.

Run:  python examples/hard_spheres_mixture.py [--out docs/figures/hard_spheres_mixture.png] [--force]
      (18 DSMC runs: 45 s on a shared core; writes the PNG
      and, beside it, the CSV of the DSMC points and the theory at them,
      hard_spheres_mixture.csv; --replot redraws the PNG from that CSV in seconds)

The mixture (d = 3, free cooling): equal diameters, equal number fractions x_1 = x_2 = 1/2,
one restitution coefficient r for every pair, mass ratios m_2/m_1 = 4 and 10 (species 1 the
lighter), as in Montanero & Garzó, Granular Matter 4, 17 (2002). Theory lines
(:mod:`granmix.theory.hard_spheres`, both APPROXIMATE):

* Maxwellian approximation (Garzó & Dufty, Phys. Rev. E 60, 5706 (1999)): every species
  Maxwellian, so a_2 = 0; T_1/T_2 from equal partial cooling rates
  (:func:`~granmix.theory.hard_spheres.maxwellian_temperature_ratio`);
* first Sonine approximation, linearised in the a_2's: the a_2 of each species and T_1/T_2
  with the a_2-corrected cooling rates, solved together
  (:func:`~granmix.theory.hard_spheres.sonine_temperature_ratio`,
  :func:`~granmix.theory.hard_spheres.sonine_mixture_a2`).

DSMC points: :func:`granmix.simulation.hard_spheres.simulate_hard_spheres` (exact: no time
step), N = 20000, 20 collisions per particle to reach the HCS, then 800 measured in 20
batches (error bars: one standard error, delete-one-batch jackknife), a fixed seed per point.
"""

from __future__ import annotations

import argparse
import io
import time
from pathlib import Path

import numpy as np

from granmix import Model
from granmix.figures import COLUMN_WIDTH, CURVE_COLORS, SPECIES_COLORS, render
from granmix.io import atomic_write_bytes, atomic_write_text
from granmix.simulation.hard_spheres import HardSphereSettings, simulate_hard_spheres
from granmix.theory.hard_spheres import (maxwellian_temperature_ratio, sonine_mixture_a2,
                                         sonine_temperature_ratio)

MASS_RATIOS = (4.0, 10.0)
R_LINE = np.linspace(0.05, 1.0, 96)
R_POINTS = (0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1)
SETTINGS = dict(n_particles=20_000, equilibrate=20, run=800, sample_every=1, batches=20)
MARKERS = {4.0: "o", 10.0: "s"}


def mixture(r: float, mass_ratio: float) -> Model:
    """The mixture of the figure: m_1 = 1, m_2 = mass_ratio, no bath (free cooling)."""
    return Model.hard_spheres(masses=[1.0, mass_ratio], fractions=[0.5, 0.5], restitution=r,
                              diameters=[1.0, 1.0], density=1.0)


def theory(r: float, mass_ratio: float) -> dict[str, float]:
    """T_1/T_2 (Maxwellian and first Sonine approximations) and the a_2's (first Sonine)."""
    model = mixture(r, mass_ratio)
    a2 = sonine_mixture_a2(model)
    return {"ratio_maxwellian": maxwellian_temperature_ratio(model),
            "ratio_sonine": sonine_temperature_ratio(model),
            "a2_1_sonine": float(a2[0]), "a2_2_sonine": float(a2[1])}


def curves() -> dict[str, np.ndarray]:
    """Theory lines on R_LINE per mass ratio, keys ``"<name>_<mass ratio>"``."""
    out = {"r": R_LINE}
    for mass_ratio in MASS_RATIOS:
        rows = [theory(r, mass_ratio) for r in R_LINE]
        for key in rows[0]:
            out[f"{key}_{mass_ratio:g}"] = np.array([row[key] for row in rows])
    return out


def measure(r: float, mass_ratio: float, seed: int) -> dict[str, float]:
    """One DSMC run: T_1/T_2 and the a_2's with their standard errors, and the run's counts."""
    result = simulate_hard_spheres(mixture(r, mass_ratio), HardSphereSettings(**SETTINGS,
                                                                             seed=seed))
    (a2, a2_error) = result.sonine_a2
    ratio, ratio_error = result.temperature_ratio
    return {"ratio": ratio, "ratio_error": ratio_error,
            "a2_1": float(a2[0]), "a2_1_error": float(a2_error[0]),
            "a2_2": float(a2[1]), "a2_2_error": float(a2_error[1]),
            "acceptance": result.acceptance, "violations": result.violations}


def points(echo=print) -> list[dict[str, float]]:
    """The DSMC points with the theory at each (seed 100 + k for the k-th point)."""
    rows = []
    for i, mass_ratio in enumerate(MASS_RATIOS):
        for j, r in enumerate(R_POINTS):
            seed = 100 + len(R_POINTS) * i + j
            start = time.perf_counter()
            row = {"mass_ratio": mass_ratio, "r": r, "seed": seed, **measure(r, mass_ratio, seed),
                   **theory(r, mass_ratio)}
            rows.append(row)
            echo(f"m2/m1 = {mass_ratio:g}, r = {r:g}: T1/T2 = {row['ratio']:.5f} +- "
                 f"{row['ratio_error']:.5f} (Maxwellian {row['ratio_maxwellian']:.5f}, first "
                 f"Sonine {row['ratio_sonine']:.5f}); a2 = {row['a2_1']:.5f} +- "
                 f"{row['a2_1_error']:.5f}, {row['a2_2']:.5f} +- {row['a2_2_error']:.5f} "
                 f"(first Sonine {row['a2_1_sonine']:.5f}, {row['a2_2_sonine']:.5f}) "
                 f"[{time.perf_counter() - start:.1f} s]")
    return rows


COLUMNS = ("mass_ratio", "r", "seed", "ratio", "ratio_error", "ratio_maxwellian", "ratio_sonine",
           "a2_1", "a2_1_error", "a2_1_sonine", "a2_2", "a2_2_error", "a2_2_sonine",
           "acceptance", "violations")


def csv_text(rows: list[dict[str, float]]) -> str:
    """The points as CSV (one header line; DSMC columns with _error, theory with the
    approximation's name)."""
    buffer = io.StringIO()
    buffer.write(",".join(COLUMNS) + "\n")
    for row in rows:
        buffer.write(",".join(f"{row[c]:.6g}" if isinstance(row[c], float) else str(row[c])
                              for c in COLUMNS) + "\n")
    return buffer.getvalue()


def read_csv(path: Path) -> list[dict[str, float]]:
    """The rows :func:`csv_text` wrote."""
    header, *body = path.read_text(encoding="utf-8").splitlines()
    names = header.split(",")
    return [{name: (int(value) if name in ("seed", "violations") else float(value))
             for name, value in zip(names, line.split(","))} for line in body]


def figure(lines: dict[str, np.ndarray], rows: list[dict[str, float]]):
    import matplotlib.pyplot as plt  # granmix.figures chose the Agg backend

    fig, (top, middle, bottom) = plt.subplots(3, 1, figsize=(COLUMN_WIDTH, 6.2), sharex=True,
                                              gridspec_kw={"height_ratios": [1.2, 0.8, 1.2]})
    r = lines["r"]
    for mass_ratio, color in zip(MASS_RATIOS, CURVE_COLORS):
        key = f"{mass_ratio:g}"
        top.plot(r, lines[f"ratio_sonine_{key}"], color=color, linewidth=1.1,
                 label=f"$m_2/m_1 = {key}$: first Sonine")
        top.plot(r, lines[f"ratio_maxwellian_{key}"], color=color, linewidth=0.9,
                 linestyle="--", label="Maxwellian approx.")
        mine = [row for row in rows if row["mass_ratio"] == mass_ratio]
        rp = np.array([row["r"] for row in mine])
        ratio = np.array([row["ratio"] for row in mine])
        error = np.array([row["ratio_error"] for row in mine])
        top.errorbar(rp, ratio, yerr=error, color=color, marker=MARKERS[mass_ratio],
                     markersize=3.5, linestyle="none", markerfacecolor="white",
                     label="DSMC")
        for name, style, shift in (("sonine", "-", -0.006), ("maxwellian", "--", 0.006)):
            theory_at = np.array([row[f"ratio_{name}"] for row in mine])
            middle.errorbar(rp + shift, 100 * (ratio / theory_at - 1), yerr=100 * error / theory_at,
                            color=color, marker=MARKERS[mass_ratio], markersize=3,
                            markerfacecolor="white" if name == "sonine" else color,
                            linestyle=style, linewidth=0.7)
        for species, scolor in zip((1, 2), SPECIES_COLORS):
            bottom.plot(r, lines[f"a2_{species}_sonine_{key}"], color=scolor, linewidth=1.0,
                        linestyle="-" if mass_ratio == MASS_RATIOS[0] else ":",
                        label=f"$a_2^{{({species})}}$, $m_2/m_1 = {key}$")
            bottom.errorbar(rp, [row[f"a2_{species}"] for row in mine],
                            yerr=[row[f"a2_{species}_error"] for row in mine], color=scolor,
                            marker=MARKERS[mass_ratio], markersize=3.5, linestyle="none",
                            markerfacecolor="white")
    top.set_ylabel(r"$T_1/T_2$", fontsize=8)
    top.legend(fontsize=5.5, loc="upper left", frameon=False)
    middle.axhline(0.0, color="0.6", linewidth=0.6, zorder=0)
    middle.set_ylabel("DSMC / theory $- 1$ (%)", fontsize=7)
    middle.text(0.02, 0.95, "open: first Sonine, filled: Maxwellian approx.",
                transform=middle.transAxes, fontsize=5.5, va="top", color="0.3")
    bottom.axhline(0.0, color="0.6", linewidth=0.6, zorder=0)
    bottom.set_ylabel(r"$a_2$ (first Sonine; DSMC points)", fontsize=7)
    bottom.set_xlabel(r"restitution coefficient $r$", fontsize=8)
    bottom.legend(fontsize=5.5, loc="upper right", frameon=False)
    bottom.text(0.02, 0.04, "DSMC: circles $m_2/m_1 = 4$, squares 10",
                transform=bottom.transAxes, fontsize=5.5, color="0.3")
    bottom.set_xlim(0.0, 1.02)
    for axes in (top, middle, bottom):
        axes.tick_params(labelsize=7)
    top.text(1.0, 1.01, r"granmix: hard spheres, $d = 3$, HCS, $x_1 = 1/2$, "
             r"$\sigma_1 = \sigma_2$; theory APPROXIMATE",
             transform=top.transAxes, ha="right", va="bottom", fontsize=5, color="0.5")
    fig.tight_layout(pad=0.3, h_pad=0.4)
    return fig


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="docs/figures/hard_spheres_mixture.png")
    parser.add_argument("--force", action="store_true", help="replace an existing figure")
    parser.add_argument("--replot", action="store_true",
                        help="redraw the figure from the CSV beside it (no simulation)")
    args = parser.parse_args()
    out = Path(args.out)
    table = out.with_suffix(".csv")
    if args.replot:
        if out.exists() and not args.force:
            raise SystemExit(f"{out} exists: give --force to replace it")
        png, _ = render(figure(curves(), read_csv(table)))
        print(f"written to {atomic_write_bytes(out, png, force=True)}")
        return
    for path in (out, table):
        if path.exists() and not args.force:
            raise SystemExit(f"{path} exists: give --force to replace it")
    start = time.perf_counter()
    lines = curves()
    rows = points()
    png, _ = render(figure(lines, rows))
    print(f"written to {atomic_write_text(table, csv_text(rows), force=True)} and "
          f"{atomic_write_bytes(out, png, force=True)} in {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
