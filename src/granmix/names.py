"""The names of the quantities in granmix's files: one vocabulary, with long_name and units.

A run file (``granmix simulate``) and a sweep file (``granmix sweep``) name a
quantity the same way: the run file's ``temperature`` is the sweep's
``sim_temperature`` (its simulation) beside ``theory_temperature`` (the exact
theory); a standard error adds ``_error``. The README's table of file
variables lists them.

Units are the model's own (:data:`UNITS_CONVENTION`): granmix has no unit
system; masses are in the unit of the masses m_a, times in the unit of
tau_c, velocities in the unit of v, energies (temperatures) in mass velocity^2.
Species are numbered 1..S in files and on the command line; Python arrays
index them 0..S-1.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Mapping

__all__ = ["COORDINATES", "HARD_SPHERE_UNITS_CONVENTION", "QUANTITIES", "SPECIES_NUMBERING",
           "UNITS_CONVENTION", "attrs"]

#: what the ``units`` attributes mean (a global attribute of every file)
UNITS_CONVENTION = (
    "the model's own units: mass as the masses m_a, time as tau_c, velocity as v; "
    "energy (temperature, T_a = m_a <|v_a|^2> / d) = mass velocity^2; '1' dimensionless"
)

#: the same for the hard-sphere kernel, which has no tau_c: its time is length / velocity
HARD_SPHERE_UNITS_CONVENTION = (
    "the model's own units: mass as the masses m_a, length as the diameters sigma_a, "
    "velocity as v, time as length / velocity (no tau_c); density n in 1/length^d; energy "
    "(temperature, T_a = m_a <|v_a|^2> / d) = mass velocity^2; '1' dimensionless"
)

#: species numbering in files and the command line, against Python arrays
SPECIES_NUMBERING = "species are numbered 1..S in files and on the command line (index a - 1 in Python arrays)"

#: long_name and units of each quantity (the base name; ``_error`` is its standard error)
QUANTITIES: Mapping[str, tuple[str, str]] = MappingProxyType({
    "temperature": ("granular temperature T_a = m_a <|v_a|^2> / d (free cooling: T_a / T_g)",
                    "energy"),
    "temperature_ratio": ("temperature ratio T_1/T_2", "1"),
    "global_temperature": ("global temperature T_g = sum_a x_a T_a (free cooling: 1)", "energy"),
    "moment": ("stationary moment mu_n = <v^n> (d > 1: <|v|^n>; free cooling: at T_g = 1)",
               "velocity^n"),
    "sonine": ("Sonine coefficient a_n of c^2 = d |v|^2 / (2 mu_2)", "1"),
    "cooling_rate": ("cooling rate Lambda tau_c of the homogeneous cooling state, "
                     "dT_g/dt = -Lambda T_g", "1"),
    "tail_exponent": ("power-law tail exponent p_a of the homogeneous cooling state, "
                      "f_a(c) ~ |c|^-(d + p_a)", "1"),
    "finite_size_temperature": ("exact T_a of the simulated N particles over the run's window",
                                "energy"),
    "moment_effective_samples": ("effective number of samples behind the error of mu_n", "1"),
    "moment_error_reliable": ("1 if the error of mu_n rests on enough effective samples", "1"),
    "sonine_error_reliable": ("1 if the error of a_n rests on enough effective samples", "1"),
    "moment_series": ("moment mu_n averaged over one measurement window", "velocity^n"),
    "sample_count": ("samples of the species in one measurement window", "1"),
    "histogram_v": ("velocity distribution P_a(v) (histogram density)", "1/velocity"),
    "histogram_v_count": ("samples in each velocity bin", "1"),
    "histogram_c": ("rescaled distribution f_a(c) (histogram density)", "1"),
    "histogram_c_count": ("samples in each bin of c", "1"),
    "c_scale": ("c_scale = sqrt(2 mu_2) at the end of equilibration; c = v / c_scale", "velocity"),
    "final_velocity": ("velocity of each particle at the end of the run", "velocity"),
    "particle_species": ("species of each particle (1-based)", "1"),
    "histogram_speed": ("distribution of the speed |c| (histogram density; d > 1)", "1"),
    "histogram_speed_count": ("samples in each bin of |c| (d > 1)", "1"),
    "histogram_v_batch_count": ("samples in each velocity bin, per batch of windows (the "
                                "histograms' batch-means errors)", "1"),
    "histogram_c_batch_count": ("samples in each bin of c, per batch of windows (hard "
                                "spheres: of snapshots; the histograms' batch-means errors)",
                                "1"),
    "histogram_batch_samples": ("samples of the species in each batch whose histograms are "
                                "counted", "1"),
    "histogram_batch_snapshots": ("snapshots in each batch whose histograms are counted "
                                  "(hard spheres)", "1"),
    "histogram_speed_batch_count": ("samples in each bin of |c|, per batch of windows (hard "
                                    "spheres: of snapshots; d > 1)", "1"),
    "log_global_temperature": ("ln T_g of the physical velocities at a window edge (free cooling)",
                               "ln energy"),
    "velocity_doublings": ("times the state's velocities were doubled (free cooling: physical "
                           "velocity = state velocity / 2^doublings)", "1"),
    "collision_frequency": ("collisions per particle per unit time nu (two per collision; "
                            "hard spheres)", "1/time"),
    "reduced_collision_frequency": ("nu / (n chi sqrt(T_g)) of the homogeneous cooling state "
                                    "(hard spheres; constant as the gas cools)",
                                    "length^(d-1)/mass^(1/2)"),
    "reduced_cooling_rate": ("zeta / (n chi sqrt(T_g)) of the homogeneous cooling state, "
                             "dT_g/dt = -zeta T_g (hard spheres; constant as the gas cools)",
                             "length^(d-1)/mass^(1/2)"),
    "bound_speed": ("speed bound w_a of the thinning at the end of the run (hard spheres)",
                    "velocity"),
    "diameter": ("diameter sigma_a (hard spheres)", "length"),
    "mass": ("mass m_a", "mass"),
    "fraction": ("number fraction x_a", "1"),
    "restitution": ("restitution coefficient r_ab", "1"),
})

#: long_name and units of the coordinates
COORDINATES: Mapping[str, tuple[str, str]] = MappingProxyType({
    "species": ("species a (1-based)", "1"),
    "partner": ("partner species b of a pair (1-based)", "1"),
    "order": ("moment order n of mu_n = <v^n>", "1"),
    "sonine_order": ("Sonine order n of a_n", "1"),
    "time": ("centre of a measurement window", "time"),
    "time_edge": ("edge of a measurement window", "time"),
    "speed": ("speed |c| = |v| / c_scale (bin centre)", "1"),
    "histogram_batch": ("batch of windows (hard spheres: of snapshots; 1-based, the "
                        "replicas' in turn) whose histograms are counted", "1"),
    "component": ("velocity component (0-based)", "1"),
    "v": ("velocity (bin centre)", "velocity"),
    "c": ("rescaled velocity c = v / c_scale (bin centre)", "1"),
    "replica": ("replica (independent system; 0-based, child k of the seed)", "1"),
})


def attrs(name: str) -> dict[str, str]:
    """``{"long_name", "units"}`` of a quantity, its ``_error`` or a coordinate ({} if unknown)."""
    base, error = (name[: -len("_error")], True) if name.endswith("_error") else (name, False)
    entry = QUANTITIES.get(base) or COORDINATES.get(base)
    if entry is None:
        return {}
    long_name, units = entry
    return {"long_name": f"standard error of the {long_name}" if error else long_name,
            "units": units}
