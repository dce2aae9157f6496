"""The tests' own 2-axis plant: two pendulums under gravity, coupled by a torsional spring between them.

``M = diag(I1, I2)``, ``C = 0``, ``N(q) = (m1 g l1 sin q1 + k (q1 - q2), m2 g l2 sin q2 + k (q2 - q1))``; the
functions live at the top level of this importable module, so the plant pickles by reference to them
(:meth:`mpadrc.plants.mechanical.MechanicalPlant.__reduce__`) and worker processes import them.
"""

from __future__ import annotations

import numpy as np

M1, M2, L1, L2, G, K = 1.0, 0.6, 0.5, 0.4, 9.81, 2.0
I1, I2 = M1 * L1**2, M2 * L2**2


def inertia(q):
    return np.array([[I1, 0.0], [0.0, I2]])


def coriolis(q, qd):
    return np.zeros((2, 2))


def gravity(q):
    return np.array([M1 * G * L1 * np.sin(q[0]) + K * (q[0] - q[1]), M2 * G * L2 * np.sin(q[1]) + K * (q[1] - q[0])])


def potential(q):
    return float(M1 * G * L1 * (1 - np.cos(q[0])) + M2 * G * L2 * (1 - np.cos(q[1])) + 0.5 * K * (q[0] - q[1]) ** 2)


def pendulum_pair():
    """The plant (a ``MechanicalPlant.from_functions``); also the factory of the tests' ``[plant]`` file."""
    from mpadrc.plants.mechanical import MechanicalPlant

    return MechanicalPlant.from_functions(
        2,
        inertia=inertia,
        coriolis=coriolis,
        gravity=gravity,
        potential=potential,
        name="pendulum-pair",
        axis_names=("left", "right"),
    )


#: The scenario's tables (no [plant]: the plant is given as an object, or by a factory file).
SCENARIO_TOML = """
[scenario]
name = "pendulums"
duration = 0.3
Ts = 1.0e-3
q0 = [0.05, -0.05]

[actuator]
tau_max = [20.0, 10.0]

[reference]
kind = "sinusoid"
amplitude = [0.2, 0.1]
frequency_hz = [1.0, 2.0]
phase_rad = [0.0, 0.0]
offset = [0.0, 0.0]

[noise]
std = 1.0e-5
seed = 1

[controllers.ladrc]
type = "ladrc"
omega0 = 120.0
omega_c = 20.0
B_hat = "nominal"

[controllers.pd]
type = "pd"
Kp = [40.0, 20.0]
Kv = [6.0, 2.0]
tau_d = 1.0e-2
"""

#: The study's keys, as CampaignStudy.create's keywords and as the [campaign]/[parameters]/[grid] file tables.
STUDY = {
    "name": "pendulums",
    "runs": 3,
    "seed": 7,
    "distribution": "nominal",
    "grid": {"ladrc": {"omega_c": [15.0, 25.0]}},
}
