"""Models, config texts and inputs shared by the tests (imported by the test modules)."""

import math

import numpy as np

from granmix.paper import FIGDISTRIB_MODEL

#: the paper's figdistrib mixture (exact rationals), and the same in floats
PAPER = FIGDISTRIB_MODEL
PAPER_FLOAT = FIGDISTRIB_MODEL.as_float()

#: the paper's figdistrib mixture: m = (1, 1/2), p = 1/2, r = 1/2, Gamma = 1/200, D = 1/200
#: (T_b = 1), tau_c = 25, written the way a user writes it
PAPER_TOML = """\
[mixture]
masses = [1.0, 0.5]
fractions = [0.5, 0.5]
restitution = [[0.5, 0.5], [0.5, 0.5]]
[bath]
friction = 0.005
noise = 0.005
[collisions]
tau_c = 25.0
"""

#: a binary hard-sphere mixture in free cooling (d = 3, m = 1, 4, r = 0.8), as config sections
HARD_SPHERE_TOML = """\
[mixture]
masses = [1.0, 4.0]
fractions = [0.5, 0.5]
restitution = 0.8
diameters = [1.0, 1.0]
dimension = 3
[collisions]
kernel = "hard_spheres"
density = 1.0
"""


def ou_gamma_dt(rng, n):
    """n values of Gamma dt for the OU transition's bit-identity tests: half log-uniform from
    1e-300 (expm1's precision) to 100, half exponential, and the edges (0, the smallest
    double, ln 2 / 2, 40 and 41 about the -40 cut, 800), shuffled."""
    gamma_dt = np.concatenate([10.0 ** rng.uniform(-300, 2, n // 2), rng.exponential(0.2, n // 2)])
    gamma_dt[:8] = [0.0, 5e-324, math.log(2) / 2, 0.3466, 1.0, 40.0, 41.0, 800.0]
    rng.shuffle(gamma_dt)
    return gamma_dt
