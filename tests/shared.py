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

#: a small, quick hard-sphere run, as a [simulation] section
SMALL_HARD_SPHERE_RUN = """\
[simulation]
n_particles = 600
t_equilibrate = 3
t_run = 30
batches = 10
seed = 5
"""


def one_line_error(capsys, code, expected):
    """Assert that a command failed as bad input should: exit status 2 and one line on
    stderr, naming ``expected``, without a traceback."""
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.startswith("granmix: error: ") and err.count("\n") == 1, err
    assert expected in err, err
    assert "Traceback" not in err


def interrupt_while_measuring(command, **popen) -> str:
    """Start ``command`` (a granmix simulate), send it SIGINT once its log says it is
    measuring, and return its stderr; asserts that it stopped as interrupted (128 + SIGINT).
    """
    import signal
    import subprocess
    import time

    process = subprocess.Popen(command, stderr=subprocess.PIPE, text=True, **popen)
    for line in process.stderr:  # a log gets one line per stage
        if "measuring" in line:
            break
    time.sleep(0.3)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=120)
    assert process.returncode == 128 + signal.SIGINT, err
    return err


def ou_gamma_dt(rng, n):
    """n values of Gamma dt for the OU transition's bit-identity tests: half log-uniform from
    1e-300 (expm1's precision) to 100, half exponential, and the edges (0, the smallest
    double, ln 2 / 2, 40 and 41 about the -40 cut, 800), shuffled."""
    gamma_dt = np.concatenate([10.0 ** rng.uniform(-300, 2, n // 2), rng.exponential(0.2, n // 2)])
    gamma_dt[:8] = [0.0, 5e-324, math.log(2) / 2, 0.3466, 1.0, 40.0, 41.0, 800.0]
    rng.shuffle(gamma_dt)
    return gamma_dt
