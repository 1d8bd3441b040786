"""Models and config texts shared by the tests (plain data, imported by the test modules)."""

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
