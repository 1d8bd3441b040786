"""``granmix plot RUN.nc``: one simulation against the exact theory.

The data are computed here (the figures module imports no theory): per species the
simulated histogram of v against the exact :math:`P_a(v)`, optional Sonine truncations,
and the derived tail (exponential for Gamma = 0, the bath's Gaussian for Gamma > 0);
below, each simulated moment over its exact value.

A hard-sphere run (no exact theory) is drawn against the APPROXIMATE theory: the
snapshots' distribution of :math:`|\\mathbf c|` (:func:`hard_sphere_distribution_data`),
or, for a run file without histograms, the measured moments over their Maxwellian
values (:func:`hard_sphere_moment_data`).
"""

from __future__ import annotations

import numpy as np

__all__ = ["distribution_items", "hard_sphere_distribution_data", "hard_sphere_moment_data",
           "run_plot_data", "sonine_orders_argument"]


def sonine_orders_argument(text: str) -> list[int]:
    """``"2,4,8"`` -> [2, 4, 8] (sorted, distinct; empty text: none)."""
    from ..errors import ParameterError

    try:
        orders = sorted({int(x) for x in text.split(",") if x.strip()})
    except ValueError:
        raise ParameterError(f"--sonine-orders {text!r}: expected integers such as 2,4,8") from None
    if any(n < 0 for n in orders):
        raise ParameterError(f"--sonine-orders {text!r}: expected non-negative orders")
    return orders


def _tail_item(model, v_positive: np.ndarray, a: int, parameters, crossover) -> dict:
    """The derived tail of species ``a`` beyond where it joins the exact P within 1 %
    (from half that velocity, so the joining shows), both sides."""
    from ..theory import tail_asymptote

    start = 0.5 * float(crossover["velocity"][a])
    far = v_positive[v_positive >= start]
    y = tail_asymptote(model, far, parameters=parameters)[a]
    kind = ("exponential tail $(B|v| + A)e^{-|v|/\\ell}$" if parameters.kind == "exponential"
            else "Gaussian tail at $T_b$")
    return {"v": np.concatenate([-far[::-1], [np.nan], far]),
            "y": np.concatenate([y[::-1], [np.nan], y]), "label": f"derived {kind}"}


def distribution_items(model, v: np.ndarray, *, sonine_orders=(), tails: bool = True) -> list[dict]:
    """Per species: the exact :math:`P_a(v)` on ``v``, the Sonine truncations
    :math:`P^{(N)}_a(v) = f^{(N)}_a(c)/\\sqrt{2\\mu_2}` (signed: negative values are
    kept, for the plot to say where) and the derived tail."""
    from ..sonine import sonine_distribution
    from ..theory import (
        stationary_distribution,
        stationary_sonine_coefficients,
        tail_crossover,
        tail_parameters,
    )
    from ..theory.characteristic import second_moments

    m = model.as_float()
    v = np.asarray(v, dtype=float)
    exact = stationary_distribution(m, v)
    scale = np.sqrt(2 * second_moments(m))
    coefficients = (stationary_sonine_coefficients(m, max(sonine_orders)) if sonine_orders else None)
    parameters = crossover = None
    if tails:
        try:
            parameters, crossover = tail_parameters(m), tail_crossover(m)
        except Exception:  # a tail the theory does not derive: drawn without it
            parameters = None
    items = []
    for a in range(m.n_species):
        item = {"label": f"species {a + 1}", "v": v, "exact": exact[a]}
        if sonine_orders:
            c = v / scale[a]
            item["sonine"] = {n: sonine_distribution(c, coefficients[a][: n + 1]) / scale[a]
                              for n in sonine_orders}
        if parameters is not None:
            item["tail"] = _tail_item(m, np.abs(v[v > 0]), a, parameters, crossover)
        items.append(item)
    return items


def run_plot_data(dataset, *, sonine_orders=()) -> dict:
    """``species`` and ``moments`` for :func:`granmix.figures.velocity_figure` from a run file."""
    from ..simulation.run_file import model_of
    from ..theory import stationary_moments

    model = model_of(dataset)
    hv = np.asarray(dataset["v"].values, dtype=float)
    width = float(np.max(np.abs(hv))) if hv.size else 1.0
    v = np.linspace(-width, width, 401)
    items = distribution_items(model, v, sonine_orders=sonine_orders)
    for a, item in enumerate(items):
        item["hist_v"] = hv
        item["hist_p"] = np.asarray(dataset["histogram_v"].isel(species=a).values, dtype=float)
        item["hist_error"] = np.asarray(dataset["histogram_v_error"].isel(species=a).values, dtype=float)
    orders = [int(n) for n in dataset["order"].values]
    theory = stationary_moments(model.as_float(), max(orders))
    moments = []
    for a in range(model.n_species):
        exact = np.array([theory[a, n] for n in orders])
        value = np.asarray(dataset["moment"].isel(species=a).values, dtype=float)
        error = np.asarray(dataset["moment_error"].isel(species=a).values, dtype=float)
        moments.append({"label": f"species {a + 1}", "order": orders, "ratio": value / exact,
                        "error": error / np.abs(exact)})
    return {"species": items, "moments": moments}


def hard_sphere_moment_data(dataset) -> dict:
    r"""The keyword arguments of :func:`granmix.figures.curve_figure` for a hard-sphere run.

    Per species the measured :math:`\langle c^{2k}\rangle / \langle c^{2k}\rangle_M`,
    :math:`\mathbf c = \mathbf v/\sqrt{2T_a/m_a}`, against k = 2 .. K: from the run's
    moments, :math:`\mu_k / [(2\mu_1/d)^k\,\Gamma(d/2 + k)/\Gamma(d/2)]` with
    :math:`\mu_k = \langle|\mathbf v|^{2k}\rangle` (1 at k = 1 by construction); its error
    the moments' standard errors of :math:`\mu_k` and :math:`\mu_1` in quadrature (their
    positive correlation left out: conservative). Beside them the Maxwellian
    approximation (1) and the first Sonine approximation,
    :math:`f_M(c)[1 + a_2 S_2(c^2)]` with the theory's :math:`a_2`, whose moments are
    :math:`1 + a_2\,k(k-1)/2` in any d (:math:`\langle x^k S_2(x)\rangle_M = \binom k2
    \langle x^k\rangle_M`, :math:`x = c^2`).
    """
    from math import lgamma

    from ..errors import ParameterError
    from ..simulation.run_file import model_of
    from ..theory import hard_spheres as hs

    model = model_of(dataset).as_float()
    d = int(model.dimension)
    h = d / 2
    orders = [int(n) for n in dataset["order"].values]
    ks = np.array([n // 2 for n in orders])
    fine_k = np.arange(1, ks.max() + 1)
    try:
        a2 = ([hs.sonine_a2(model)] if model.n_species == 1
              else [float(a) for a in hs.sonine_mixture_a2(model)])
    except ParameterError:  # the approximation has no solution here: drawn without it
        a2 = None
    lines = [{"x": fine_k, "y": np.ones(len(fine_k)), "label": "Maxwellian approximation",
              "color": "0.45", "linestyle": ":", "linewidth": 1.0, "key": "maxwellian"}]
    points = []
    colors = ("#1f5fa8", "#c0392b", "#2e8b57", "#8e44ad")
    for a in range(model.n_species):
        color = colors[a % len(colors)]
        mu = np.asarray(dataset["moment"].isel(species=a).values, dtype=float)
        error = np.asarray(dataset["moment_error"].isel(species=a).values, dtype=float)
        log_maxwell = ks * np.log(2 * mu[0] / d) + np.array([lgamma(h + k) - lgamma(h)
                                                             for k in ks])
        ratio = mu / np.exp(log_maxwell)
        relative = np.sqrt((error / mu) ** 2 + (ks * error[0] / mu[0]) ** 2)
        keep = ks >= 2
        species = f"species {a + 1}" if model.n_species > 1 else "DSMC"
        if a2 is not None:
            lines.append({"x": fine_k, "y": 1 + a2[a] * fine_k * (fine_k - 1) / 2,
                          "label": "first Sonine approximation"
                                   + (f", species {a + 1}" if model.n_species > 1 else ""),
                          "color": color, "linestyle": "--", "key": f"species {a + 1}"})
        points.append({"x": ks[keep], "y": ratio[keep], "error": (ratio * relative)[keep],
                       "key": f"species {a + 1}", "color": color,
                       "label": f"DSMC, {species}" if model.n_species > 1 else "DSMC"})
    return {"x_label": r"moment index $k$",
            "y_label": r"$\langle c^{2k}\rangle / \langle c^{2k}\rangle_{\mathrm{M}}$",
            "lines": lines, "points": points, "reference": 1.0}


#: at most this many bins drawn per species (neighbouring bins are merged)
DRAWN_BINS = 60


def hard_sphere_distribution_data(dataset) -> dict:
    r"""The keyword arguments of :func:`granmix.figures.curve_figure` (log ordinate) for the
    speed distribution of a hard-sphere run with histograms.

    Per species the measured density of :math:`|\mathbf c|` (``histogram_speed``; d = 1:
    of :math:`|c|`, the two sides of ``histogram_c`` folded), neighbouring bins merged to
    at most :data:`DRAWN_BINS`, those of 5 counts or more (``counts`` of each point), with
    batch-means errors (Poisson in earlier files), beside
    the Maxwellian :math:`\frac{2}{\Gamma(d/2)}s^{d-1}e^{-s^2}` and the first Sonine
    approximation, that density times :math:`1 + a_2 S_2(s^2)`, :math:`S_2(x) = x^2/2 - (d+2)x/2 + d(d+2)/8`,
    with the theory's :math:`a_2`, both at the run's measured :math:`T_a`
    (:math:`s = \rho|\mathbf c|`, :math:`\rho = c_a/\sqrt{2T_a/m_a}`, ``c_scale`` :math:`c_a`).
    """
    from math import gamma

    from ..errors import ParameterError
    from ..simulation.run_file import merged_histogram, model_of
    from ..theory import hard_spheres as hs

    model = model_of(dataset).as_float()
    d = int(model.dimension)
    try:
        a2 = ([hs.sonine_a2(model)] if model.n_species == 1
              else [float(x) for x in hs.sonine_mixture_a2(model)])
    except ParameterError:
        a2 = None
    name = "histogram_speed" if d > 1 else "histogram_c"
    raw = np.asarray(dataset[f"{name}_count"].values, dtype=float)
    batched = f"{name}_batch_count" in dataset  # batch-means errors (earlier files: Poisson)
    raw_batches = (np.asarray(dataset[f"{name}_batch_count"].values, dtype=float) if batched
                   else None)
    with np.errstate(invalid="ignore", divide="ignore"):  # 1 / (samples x bin width)
        scales = np.nanmean(np.where(raw > 0, dataset[name].values / raw, np.nan), axis=1)
    if d > 1:
        centres = np.asarray(dataset["speed"].values, dtype=float)
        counts, batch_counts = raw, raw_batches
    else:  # |c| from both sides of c (a bin about c = 0, with an odd number, left out)
        c = np.asarray(dataset["c"].values, dtype=float)
        positive = np.nonzero(c > 0)[0]
        centres = c[positive]
        counts = raw[:, positive] + raw[:, len(c) - 1 - positive]
        batch_counts = (raw_batches[..., positive] + raw_batches[..., len(c) - 1 - positive]
                        if batched else None)
    width = centres[1] - centres[0]
    lines, points = [], []
    colors = ("#1f5fa8", "#c0392b", "#2e8b57", "#8e44ad")
    for a in range(model.n_species):
        color = colors[a % len(colors)]
        scale = float(scales[a])
        last = int(np.nonzero(counts[a])[0].max()) + 1 if np.any(counts[a] > 0) else 1
        starts = np.arange(0, last, max(1, -(-last // DRAWN_BINS)))
        sizes = np.diff(np.append(starts, last))
        x = centres[0] - width / 2 + (starts + sizes / 2) * width
        y, error = merged_histogram(
            counts[a], scale, starts, last,
            batch_counts[:, a] if batched else None,
            dataset["histogram_batch_snapshots"].values if batched else None)
        # a merged bin of at least 5 counts: a bin of one or two has an error bar as large
        # as its value, whose lower end would stretch the log axis over tens of decades
        merged_counts = np.add.reduceat(counts[a][:last], starts)
        keep = merged_counts >= 5
        t = float(dataset["temperature"].values[a])
        rho = float(dataset["c_scale"].values[a]) / np.sqrt(2 * t / float(model.masses[a]))
        # over the drawn bins: the log axis then spans the measured range, not the zero at 0
        fine = np.linspace(x[keep].min(), x[keep].max(), 300)
        s = rho * fine
        maxwell = rho * 2 / gamma(d / 2) * s ** (d - 1) * np.exp(-s * s)
        suffix = f", species {a + 1}" if model.n_species > 1 else ""
        lines.append({"x": fine, "y": maxwell,
                      "label": "Maxwellian approximation (dotted)" if a == 0 else None,
                      "color": color, "linestyle": ":", "linewidth": 1.0,
                      "key": f"maxwellian {a + 1}"})
        if a2 is not None:
            x2 = s * s
            sonine = maxwell * (1 + a2[a] * (x2 * x2 / 2 - (d + 2) * x2 / 2 + d * (d + 2) / 8))
            lines.append({"x": fine, "y": sonine,
                          "label": f"first Sonine approximation{suffix}",
                          "color": color, "linestyle": "--", "key": f"species {a + 1}"})
        points.append({"x": x[keep], "y": y[keep], "error": error[keep], "color": color,
                       "key": f"species {a + 1}", "label": f"DSMC{suffix}",
                       "counts": merged_counts[keep]})
    return {"x_label": r"scaled speed $|\mathbf{c}| = |\mathbf{v}|/\sqrt{2T_a/m_a}$",
            "y_label": r"density of $|\mathbf{c}|$", "lines": lines, "points": points,
            "y_log": True}
