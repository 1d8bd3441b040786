"""Line plots of a sweep: theory as lines, simulation as points with error bars."""

from __future__ import annotations

import copy
import json
from typing import Any, Mapping

import numpy as np

from ..errors import ParameterError

__all__ = ["plot_sweep", "resolve_variables"]

#: Above this many hue values a colour bar replaces the legend.
MAX_LEGEND_ENTRIES = 8
#: Abscissae of the theory curve between the sweep's smallest and largest x.
FINE_POINTS = 121
#: The same for a hard-sphere sweep, whose approximations cost ~0.1 s a model.
FINE_POINTS_HARD_SPHERES = 41


def _names(dataset) -> list[str]:
    names = set()
    for name in dataset.data_vars:
        for prefix in ("theory_", "sim_"):
            if name.startswith(prefix):
                name = name[len(prefix):]
        if name.endswith("_error"):
            continue
        names.add(name)
    return sorted(names)


#: The theories of a hard-sphere sweep, by the suffix of their variables: the legend's
#: text and the line style (Maxwellian solid, first Sonine dashed).
APPROXIMATIONS = {
    "maxwellian": ("Maxwellian approximation", "-"),
    "first_sonine": ("first Sonine approximation", "--"),
}


def _is_hard_spheres(dataset) -> bool:
    return dataset.attrs.get("kernel") == "hard_spheres"


def resolve_variables(dataset, y: str) -> dict[str, tuple[str, str | None]]:
    """``{"theory": (name, None), "simulation": (name, error name)}`` for a quantity ``y``.

    ``y`` is a quantity (``temperature_ratio``: both the theory and the
    simulation are drawn) or a variable's full name (``sim_sonine``,
    ``wall_time``). A hard-sphere sweep's theories are approximations: ``y`` then
    gives ``"theory_maxwellian"`` (``theory_<y>_maxwellian``) and
    ``"theory_first_sonine"`` (``theory_<y>_first_sonine``), where the sweep has them.
    """
    found: dict[str, tuple[str, str | None]] = {}
    if _is_hard_spheres(dataset) and y not in dataset.data_vars:
        for suffix in APPROXIMATIONS:
            if f"theory_{y}_{suffix}" in dataset.data_vars:
                found[f"theory_{suffix}"] = (f"theory_{y}_{suffix}", None)
        if f"sim_{y}" in dataset.data_vars:
            error = f"sim_{y}_error"
            found["simulation"] = (f"sim_{y}", error if error in dataset.data_vars else None)
        if found:
            return found
    if y in dataset.data_vars:
        error = f"{y}_error" if f"{y}_error" in dataset.data_vars else None
        kind = "simulation" if y.startswith("sim_") else "theory"
        found[kind] = (y, error)
        return found
    if f"theory_{y}" in dataset.data_vars:
        found["theory"] = (f"theory_{y}", None)
    if f"sim_{y}" in dataset.data_vars:
        error = f"sim_{y}_error"
        found["simulation"] = (f"sim_{y}", error if error in dataset.data_vars else None)
    if not found:
        raise ParameterError(
            f"--y {y}: the sweep has no such variable; choose one of {', '.join(_names(dataset))}"
        )
    return found


#: Symbols (mathtext) of the sweep axes, for axis labels and legend entries.
SYMBOLS = {
    "zeta": r"$\zeta$", "p": r"$p$", "r": r"$r$", "r11": r"$r_{11}$", "r22": r"$r_{22}$",
    "r12": r"$r_{12}$", "x": r"$x$", "y": r"$y$", "m1": r"$m_1$", "m2": r"$m_2$",
    "friction": r"$\Gamma$", "noise": r"$D$", "bath_temperature": r"$T_b$", "tau_c": r"$\tau_c$",
    "n_particles": r"$N$", "species": "species", "order": r"$n$", "sonine_order": r"$n$",
    "density": r"$n$", "contact_value": r"$\chi$", "dimension": r"$d$",
}
#: Axis labels with symbols; the NetCDF long_name (plain text) for anything else.
MATH_LABELS = {
    "zeta": r"mass ratio $\zeta = m_1/m_2$",
    "p": r"number fraction $p = x_1$",
    "r": r"restitution coefficient $r$",
    "r11": r"restitution coefficient $r_{11}$",
    "r22": r"restitution coefficient $r_{22}$",
    "r12": r"restitution coefficient $r_{12}$",
    "x": r"restitution asymmetry $x = r_{11} - r_{22}$",
    "y": r"restitution ratio $y = r_{22}/r_{11}$",
    "m1": r"mass $m_1$",
    "m2": r"mass $m_2$",
    "friction": r"bath friction $\Gamma$",
    "noise": r"bath noise $D$",
    "bath_temperature": r"bath temperature $T_b = D/\Gamma$",
    "tau_c": r"mean collision time $\tau_c$",
    "n_particles": r"number of particles $N$",
    "temperature_ratio": r"temperature ratio $T_1/T_2$",
    "temperature": r"temperature $T_a = m_a\langle v_a^2\rangle$",
    "global_temperature": r"global temperature $T_g = \sum_a x_a T_a$",
    "moment": r"moment $\mu_n = \langle v^n\rangle$",
    "sonine": r"Sonine coefficient $a_n$",
    "wall_time": "wall time of a point",
    "density": r"number density $n$",
    "contact_value": r"contact value $\chi$",
    "dimension": r"dimension $d$",
    "sonine_a2": r"Sonine coefficient $a_2$",
    "cooling_rate": r"cooling rate $\zeta/\nu$",
    "reduced_cooling_rate": r"reduced cooling rate $\zeta/(n\chi\sqrt{T})$",
    "collision_frequency": r"collision frequency $\nu$",
    "partial_cooling_rate": r"partial cooling rate $\zeta_a$",
    "acceptance_rate": "acceptance (collisions per candidate)",
    "violation_rate": "bound violations per collision",
}
#: A hard-sphere sweep's labels where they differ (T_a in any d: m_a <|v_a|^2> / d).
HARD_SPHERE_LABELS = {
    "temperature": r"temperature $T_a = m_a\langle|\mathbf{v}_a|^2\rangle/d$",
}


def _label(coord_or_var, fallback: str, *, hard_spheres: bool = False) -> str:
    attrs = getattr(coord_or_var, "attrs", {})
    text = ((HARD_SPHERE_LABELS.get(fallback) if hard_spheres else None)
            or MATH_LABELS.get(fallback) or attrs.get("long_name", fallback))
    units = attrs.get("units")
    if units and units != "1":
        text = f"{text} [{units}]"
    return text


def _is_geometric(values: np.ndarray) -> bool:
    values = np.asarray(values, dtype=float)
    if values.size < 3 or np.any(values <= 0):
        return False
    ratios = values[1:] / values[:-1]
    return bool(np.allclose(ratios, ratios[0], rtol=1e-6) and not np.isclose(ratios[0], 1))


def _select(dataset, sel: Mapping[str, Any] | None):
    for dim, value in (sel or {}).items():
        if dim not in dataset.dims and dim not in dataset.coords:
            raise ParameterError(
                f"--sel {dim}={value}: the sweep has no dimension {dim!r}; it has {', '.join(dataset.dims)}"
            )
        coord = dataset[dim]
        if coord.dtype == bool:
            dataset = dataset.sel({dim: _boolean(dim, value)})
        elif f"{dim}_values" in dataset.coords:
            dataset = dataset.isel({dim: _list_index(dataset, dim, value)})
        elif np.issubdtype(coord.dtype, np.number):
            try:
                number = float(value)
            except ValueError:
                raise ParameterError(
                    f"--sel {dim}={value}: expected a number (the sweep's {dim} runs from "
                    f"{_fmt(coord.values.min())} to {_fmt(coord.values.max())}; the nearest "
                    "is taken)") from None
            dataset = dataset.sel({dim: number}, method="nearest")
        else:
            try:
                dataset = dataset.sel({dim: value})
            except KeyError:
                raise ParameterError(
                    f"--sel {dim}={value}: expected one of "
                    f"{', '.join(map(str, np.atleast_1d(coord.values)))}") from None
    return dataset


def _list_index(dataset, dim: str, value) -> int:
    """The position along a list-valued axis (``diameters``: one list per point) of the
    --sel value ``value``: one of its lists, comma-separated (``1,2``), or its index."""
    lists = np.asarray(dataset[f"{dim}_values"].values, dtype=float)
    lists = lists.reshape(len(lists), -1)  # a matrix axis (restitution): its entries row by row
    text = str(value).strip().strip("[]")
    try:
        wanted = [float(part) for part in text.split(",")]
    except ValueError:
        wanted = None
    if wanted is not None and len(wanted) > 1:
        for k, row in enumerate(lists):
            if row.size == len(wanted) and np.allclose(row, wanted, rtol=1e-9, atol=0):
                return k
    elif wanted is not None and float(wanted[0]).is_integer() and 0 <= wanted[0] < len(lists):
        return int(wanted[0])
    choices = " or ".join(",".join(_fmt(v) for v in row) for row in lists)
    raise ParameterError(f"--sel {dim}={value}: expected one of the sweep's {dim} lists, "
                         f"comma-separated ({choices}), or its index 0..{len(lists) - 1}")


def _axis_list(dataset, dim: str, index) -> list:
    """The list (or matrix) of a list-valued axis (``diameters``) at its ``index``."""
    return np.asarray(dataset[f"{dim}_values"].sel({dim: index}).values).tolist()


def _fmt_list(values) -> str:
    """A list-valued axis' list for a legend or title: ``[1, 2]``."""
    values = np.asarray(values)
    if values.ndim == 0:
        return _fmt(values.item())
    return "[" + ", ".join(_fmt_list(v) for v in values) + "]"


def _boolean(dim: str, value) -> bool:
    """A --sel value for a true/false axis (``cooling``): true, false, 1 or 0."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    text = str(value).strip().lower()
    if text in ("true", "1", "1.0", "yes"):
        return True
    if text in ("false", "0", "0.0", "no"):
        return False
    raise ParameterError(f"--sel {dim}={value}: {dim} is true or false")


def _point_spec(dataset):
    """The sweep's base config, rules, constants and theory order, from the file's attributes."""
    import json

    from .spec import SweepSpec

    attrs = dataset.attrs
    if "base_config" not in attrs:
        return None
    return SweepSpec(base=json.loads(attrs["base_config"]), axes=[],
                     constants=json.loads(attrs.get("constants", "{}") or "{}"),
                     rules=json.loads(attrs.get("rules", "[]") or "[]"),
                     order=int(attrs.get("theory_order", 8)))


def _scalar(value):
    value = np.asarray(value)
    if value.ndim:
        value = value.reshape(-1)[0] if value.size == 1 else value
    item = value.item() if np.ndim(value) == 0 else value.tolist()
    return item


class _FineTheory:
    """The exact theory of ``quantity`` on a fine grid of the model parameter ``x``, the
    other sweep axes held at the plotted line's values (the sweep's own config, rules
    and theory order); ``reason`` says why not where it cannot be (then None)."""

    def __init__(self, dataset, x: str, quantity: str, full=None):
        from ..config import SWEEP_MODEL_KEYS
        from .evaluate import THEORY_DIMS
        from .hard_spheres import HARD_SPHERE_THEORY_DIMS

        self.dataset, self.x, self.quantity = dataset, x, quantity
        self.full = dataset if full is None else full  # before the selection: every label
        self.spec = _point_spec(dataset)
        self.reason = None
        self.hard_spheres = _is_hard_spheres(dataset)
        table = HARD_SPHERE_THEORY_DIMS if self.hard_spheres else THEORY_DIMS
        self.cache: dict = {}  # a grid point's theory, shared by the lines drawn from it
        xs = np.asarray(dataset[x].values)
        if quantity not in table or quantity == "finite_size_temperature":
            self.reason = "it depends on each simulation's particles and window"
        elif x not in SWEEP_MODEL_KEYS:
            self.reason = f"{x} is not a model parameter: the theory does not depend on it"
        elif self.spec is None or dataset.attrs.get("combine", "product") != "product":
            self.reason = "the sweep's config is not in the file"
        elif f"{x}_values" in dataset.coords:  # its index is no parameter to interpolate
            self.reason = f"{x} is one list per point"
        elif not np.issubdtype(xs.dtype, np.number) or xs.size < 2:
            self.reason = f"{x} is not a numeric axis of several values"
        if self.reason is None:
            low, high = float(np.min(xs)), float(np.max(xs))
            # the hard-sphere approximations solve nonlinear equations (~0.1 s a model)
            points = FINE_POINTS_HARD_SPHERES if self.hard_spheres else FINE_POINTS
            self.grid = (np.geomspace(low, high, points) if _is_geometric(np.sort(xs))
                         else np.linspace(low, high, points))
            self.grid = np.union1d(self.grid, xs.astype(float))  # through the sweep's points
            self.dims = table[quantity]

    def theory(self, constants: dict):
        """The theory values of the model with these sweep constants (cached)."""
        from ..config import model_from_config
        from .evaluate import theory_values
        from .hard_spheres import hard_sphere_theory_values

        key = json.dumps(constants, sort_keys=True, default=str)
        if key not in self.cache:
            spec = copy.copy(self.spec)
            spec.constants = constants
            try:
                config = spec.config(0)
                model = model_from_config({k: v for k, v in config.items()
                                           if k in ("mixture", "bath", "collisions")})
                self.cache[key] = (hard_sphere_theory_values(model) if self.hard_spheres
                                   else theory_values(model, spec.order))
            except Exception:  # a refused model or no stationary state: a gap in the line
                self.cache[key] = None
        return self.cache[key]

    def values(self, line_array, pick: Mapping[str, Any]):
        """The theory on :attr:`grid` for the line whose (selected) theory array is
        ``line_array``; None where a model of the grid is refused (then the line is
        drawn through the sweep's points)."""
        from .spec import PARAMETERS

        data = self.dataset
        fixed = {}
        # every axis of the sweep, also those --sel fixed (a scalar coordinate after the
        # selection, no longer a dimension of ``data``)
        for dim in self.full.dims:
            if dim == self.x or dim not in PARAMETERS:
                continue
            if f"{dim}_values" in self.full.coords:
                # a list per point (diameters): the line's list, not its index along the axis
                value = _axis_list(self.full, dim, pick.get(dim, _scalar(
                    line_array.coords[dim].values if dim in line_array.coords
                    else data[dim].values)))
            elif dim in pick:
                value = pick[dim]
            else:
                value = _scalar(line_array.coords[dim].values if dim in line_array.coords
                                else data[dim].values)
            fixed[dim] = value.item() if isinstance(value, np.generic) else value
        index = []
        for dim in self.dims:
            coordinate = line_array.coords.get(dim)
            if coordinate is None or coordinate.size != 1:
                return None
            index.append(np.atleast_1d(self.full[dim].values).tolist().index(_scalar(coordinate.values)))
        out = np.full(len(self.grid), np.nan)
        for k, value in enumerate(self.grid):
            values = self.theory({**self.spec.constants, **fixed, self.x: float(value)})
            if values is None or self.quantity not in values:
                continue
            result = values[self.quantity]
            for i in index:
                result = result[i]
            out[k] = float(result)
        return out


def plot_sweep(
    dataset,
    *,
    x: str,
    y: str,
    hue: str | None = None,
    sel: Mapping[str, Any] | None = None,
    ax=None,
    logx: bool | None = None,
):
    """Draw ``y`` against the sweep axis ``x``, one line per value of ``hue``.

    The exact theory is drawn as smooth lines, evaluated on a fine grid of
    ``x`` between the sweep's points (where ``x`` is a model parameter; else,
    and for the finite-N temperatures, through the sweep's points, as the
    legend says), and the simulation as open markers with their standard
    errors as bars, in the colour of their ``hue`` value; the legend says
    which style is which.
    Every other dimension must be fixed with ``sel`` (nearest value), or have
    length 1; a quantity with one extra dimension (``species``) uses it as
    ``hue`` when none is given.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib
    from matplotlib.figure import Figure

    if ax is None:
        # a bare Figure needs no GUI backend and no pyplot state
        figure = Figure(figsize=(6.4, 4.4), layout="constrained")
        ax = figure.subplots()
    else:
        figure = ax.figure
    if "point" in dataset.dims and x in dataset.coords and x not in dataset.dims:
        dataset = dataset.swap_dims(point=x)
    if x not in dataset.dims:
        raise ParameterError(
            f"--x {x}: not an axis of the sweep; its axes are {', '.join(d for d in dataset.dims)}"
        )
    if hue is not None and hue not in dataset.dims:
        raise ParameterError(f"--hue {hue}: not a dimension of the sweep; it has {', '.join(dataset.dims)}")
    if hue == x:
        raise ParameterError(f"--hue {hue}: must differ from --x")
    if (_is_hard_spheres(dataset) and "sim_sonine" in dataset.data_vars
            and "sim_sonine_a2" not in dataset.data_vars
            and 2 in np.atleast_1d(dataset["sonine_order"].values)):
        # a_2 beside its first Sonine approximation (theory_sonine_a2_first_sonine)
        dataset = dataset.assign({
            name.replace("sonine", "sonine_a2"): dataset[name].sel(sonine_order=2, drop=True)
            for name in ("sim_sonine", "sim_sonine_error") if name in dataset.data_vars})
    for dim, flag in ((x, "--x"), (hue, "--hue")):
        if dim is not None and dim in (sel or {}):
            raise ParameterError(f"--sel {dim}={sel[dim]}: {dim} is the {flag} axis, drawn "
                                 "whole; fix another dimension")
    unselected = dataset
    dataset = _select(dataset, sel)
    variables = resolve_variables(dataset, y)

    def prepared(name: str):
        array = dataset[name]
        extra = [d for d in array.dims if d not in (x, hue)]
        squeeze = [d for d in extra if array.sizes[d] == 1]
        array = array.squeeze(squeeze, drop=False) if squeeze else array
        return array, [d for d in extra if d not in squeeze]

    chosen_hue = hue
    for name, _ in variables.values():
        _, extra = prepared(name)
        if chosen_hue is None and len(extra) == 1:
            chosen_hue = extra[0]
            extra = []
        extra = [d for d in extra if d != chosen_hue]
        if extra:
            raise ParameterError(
                f"--y {y}: {name} also varies along {', '.join(extra)}: fix "
                + " ".join(f"--sel {d}=VALUE" for d in extra)
                + (" or pass --hue" if chosen_hue is None else "")
            )

    xs = np.asarray(dataset[x].values)
    hue_values = list(dataset[chosen_hue].values) if chosen_hue else [None]
    colors = matplotlib.rcParams["axes.prop_cycle"].by_key().get("color", ["C0"])
    colorbar = None
    # a list-valued hue (diameters) is named by its lists in the legend, never a colour scale
    list_hue = chosen_hue is not None and f"{chosen_hue}_values" in dataset.coords
    numeric_hue = (chosen_hue is not None and not list_hue
                   and np.issubdtype(np.asarray(hue_values).dtype, np.number))
    if numeric_hue and len(hue_values) > MAX_LEGEND_ENTRIES:
        # many lines: a colour scale reads better than a long legend
        norm = matplotlib.colors.Normalize(float(min(hue_values)), float(max(hue_values)))
        if _is_geometric(np.sort(np.asarray(hue_values, dtype=float))):
            norm = matplotlib.colors.LogNorm(float(min(hue_values)), float(max(hue_values)))
        colorbar = matplotlib.cm.ScalarMappable(norm=norm, cmap="viridis")
        colors = [colorbar.to_rgba(float(v)) for v in hue_values]
    # the theory lines: the exact theory, or a hard-sphere sweep's approximations
    theories = []  # (variable, legend text, line style)
    for key, (name, _) in variables.items():
        if key == "theory":
            theories.append((name, "exact theory", "-"))
        elif key.startswith("theory_"):
            text, style = APPROXIMATIONS[key[len("theory_"):]]
            theories.append((name, text, style))
    fine = {}  # per theory variable: its theory on a fine grid of x (one cache for all)
    cache: dict = {}
    at_points_only = {}
    for name, _, _ in theories:
        fine[name] = _FineTheory(dataset, x, name[len("theory_"):], full=unselected)
        fine[name].cache = cache
        at_points_only[name] = False
    for k, value in enumerate(hue_values):
        color = colors[k % len(colors)]
        shown_value = (_fmt_list(_axis_list(dataset, chosen_hue, value)) if list_hue
                       else _fmt(value))
        label = (None if value is None or colorbar is not None
                 else f"{SYMBOLS.get(chosen_hue, chosen_hue)} = {shown_value}")
        pick = {} if value is None else {chosen_hue: value}

        def picked(array):
            return array.sel({d: v for d, v in pick.items() if d in array.dims})
        shown = False
        for name, _, style in theories:
            array, _ = prepared(name)
            line_array = picked(array)
            line = np.asarray(line_array.transpose(x, ...).values, dtype=float).reshape(len(xs))
            grid = fine[name]
            fine_line = None if grid.reason else grid.values(line_array, pick)
            this = None if shown else label
            if fine_line is not None:
                ax.plot(grid.grid, fine_line, linestyle=style, color=color, label=this,
                        linewidth=1.6, zorder=2)
            else:
                order = np.argsort(xs)
                ax.plot(xs[order], line[order], linestyle=style, color=color, label=this,
                        linewidth=1.6, zorder=2)
                at_points_only[name] = True
            shown = True
        if "simulation" in variables:
            name, error_name = variables["simulation"]
            array, _ = prepared(name)
            points = np.asarray(picked(array).transpose(x, ...).values, dtype=float).reshape(len(xs))
            errors = None
            if error_name is not None:
                error_array, _ = prepared(error_name)
                errors = np.asarray(picked(error_array).transpose(x, ...).values, dtype=float).reshape(len(xs))
            ax.errorbar(xs, points, yerr=errors, fmt="o", color=color, markersize=4.5, capsize=3,
                        markerfacecolor="white", markeredgewidth=1.2, elinewidth=1.0, zorder=3,
                        label=None if shown else label)
    if logx if logx is not None else _is_geometric(xs):
        ax.set_xscale("log")
    hard_spheres = _is_hard_spheres(dataset)
    if f"{x}_values" in dataset.coords:  # a list per point: its lists at their positions
        ax.set_xlabel(_label(dataset[f"{x}_values"], x, hard_spheres=hard_spheres))
        ax.set_xticks(xs, [_fmt_list(_axis_list(dataset, x, v)) for v in xs])
    else:
        ax.set_xlabel(_label(dataset[x], x, hard_spheres=hard_spheres))
    first = next(iter(variables.values()))[0]
    ax.set_ylabel(_label(dataset[first], y, hard_spheres=hard_spheres).replace("simulated ", ""))
    handles, labels = ax.get_legend_handles_labels()
    from matplotlib.lines import Line2D

    styles = []  # the legend's key to the styles, where the lines' colours name the hue
    for name, text, style in theories:
        if at_points_only[name]:
            text += f" (at the sweep's points: {fine[name].reason or 'a model was refused'})"
        styles.append((Line2D([], [], color="0.3", linestyle=style, linewidth=1.6), text))
    if "simulation" in variables:
        styles.append((Line2D([], [], color="0.3", marker="o", markerfacecolor="white",
                              markeredgewidth=1.2, linestyle="none"),
                       ("DSMC (exact, ± 1 s.e.)" if hard_spheres else "simulation (± 1 s.e.)")))
    if len(styles) > 1 or any(at_points_only.values()):
        handles += [h for h, _ in styles]
        labels += [t for _, t in styles]
    if handles:
        ax.legend(handles, labels, frameon=False)
    if colorbar is not None:
        figure.colorbar(colorbar, ax=ax, label=_label(dataset[chosen_hue], chosen_hue))
    if sel:
        ax.set_title(", ".join(
            f"{SYMBOLS.get(d, d)} = "
            + (_fmt_list(dataset[f"{d}_values"].values) if f"{d}_values" in dataset.coords
               else _fmt(v)) for d, v in sel.items()), fontsize="medium")
    return figure


def _fmt(value) -> str:
    if isinstance(value, (float, np.floating)):
        return f"{float(value):.4g}"
    return str(value)
