"""The new user's three plants, their scenario files and the checks of the words and units of every text.

The plants are not in the package: a carriage on an inclined rail (n = 1, metres, ``from_symbolic``, viscous
friction as a velocity-dependent external force), a three-joint arm in a vertical plane (n = 3, radians,
``from_symbolic``) and an underwater vehicle in surge, sway, heave and yaw (n = 4, metres and a radian,
``from_functions``, added mass and quadratic drag).  They are written, as a user writes them, into one file
``plants.py`` of a folder beside one scenario file per plant; the suite's modules take that folder through the
command line (``FILE.py:FACTORY``) and through the API.

Scenario keys used: ``[plant] factory``, ``[scenario] name, description, duration, Ts, transient_s, q0``,
``[actuator] tau_max``, ``[reference] kind = "constant"`` with no other key (its default value, zero on every axis:
the reference keys carry no unit names to rename), the three ``[controllers.NAME]`` entries.  No ``[noise]`` table.
"""

from __future__ import annotations

import importlib.util
import re
from dataclasses import dataclass
from pathlib import Path

PLANTS_PY = '''
"""Three plants of one's own."""
import numpy as np
import sympy as sp

from mpadrc import MechanicalPlant
from mpadrc.plants.protocol import WorkingRange


def slide(params=None):
    """n = 1 (sympy): a carriage on a rail inclined by incl, a cable-carrier spring k, viscous friction c."""
    x = sp.Symbol("x", real=True)
    m, g, k, c, incl = sp.symbols("m g k c incl", positive=True)
    return MechanicalPlant.from_symbolic(
        (x,), sp.Matrix([[m]]), m * g * sp.sin(incl) * x + k * x**2 / 2,
        params={m: 2.5, g: 9.81, k: 40.0, c: 8.0, incl: 0.2},
        external=lambda q, qd, t: [-c * qd[0]],
        name="rail-slide", axis_names=("carriage",), axis_units=("m",),
        working_range=WorkingRange(np.array([0.0]), np.array([0.4])),
    )


def arm3(params=None):
    """n = 3 (sympy): a planar three-joint arm in a vertical plane, point masses at the joints and the tip, rotors."""
    q = sp.symbols("q1 q2 q3", real=True)
    l1, l2, l3, m1, m2, m3, Jm, g = sp.symbols("l1 l2 l3 m1 m2 m3 Jm g", positive=True)
    a1, a2, a3 = q[0], q[0] + q[1], q[0] + q[1] + q[2]
    p1 = sp.Matrix([l1 * sp.sin(a1), -l1 * sp.cos(a1)])
    p2 = p1 + sp.Matrix([l2 * sp.sin(a2), -l2 * sp.cos(a2)])
    p3 = p2 + sp.Matrix([l3 * sp.sin(a3), -l3 * sp.cos(a3)])
    M = Jm * sp.eye(3)
    V = 0
    for mi, p in ((m1, p1), (m2, p2), (m3, p3)):
        Jp = p.jacobian(sp.Matrix(q))
        M += mi * Jp.T * Jp
        V += mi * g * p[1]
    return MechanicalPlant.from_symbolic(
        q, M, V,
        params={l1: 0.3, l2: 0.25, l3: 0.1, m1: 1.5, m2: 1.0, m3: 0.4, Jm: 0.02, g: 9.81},
        name="three-joint-arm", axis_names=("shoulder", "elbow", "wrist"),
        working_range=WorkingRange(np.full(3, -np.pi / 2), np.full(3, np.pi / 2)),
    )


MU, MV, MW, IZ = 40.0, 55.0, 60.0, 3.0   # kg (rigid plus added mass: surge, sway, heave), kg m^2 (yaw)
DL = np.array([20.0, 30.0, 35.0, 2.0])   # linear drag, N s/m (N m s/rad in yaw)
DQ = np.array([40.0, 60.0, 70.0, 1.0])   # quadratic drag, N s^2/m^2 (N m s^2/rad^2 in yaw)
W_NET = 5.0                              # weight minus buoyancy, N


def rov_inertia(q):
    """Earth-frame M(q) = R(psi) diag(MU, MV) R(psi)^T in the horizontal plane, MW in heave, IZ in yaw."""
    c, s = np.cos(q[3]), np.sin(q[3])
    d = 0.5 * (MU - MV)
    return np.array([[MU * c * c + MV * s * s, 2.0 * d * s * c, 0.0, 0.0],
                     [2.0 * d * s * c, MU * s * s + MV * c * c, 0.0, 0.0],
                     [0.0, 0.0, MW, 0.0],
                     [0.0, 0.0, 0.0, IZ]])


def rov_coriolis(q, qd):
    """The Christoffel C of rov_inertia (M depends on psi only)."""
    d = 0.5 * (MU - MV)
    s2, c2 = np.sin(2.0 * q[3]), np.cos(2.0 * q[3])
    r = qd[3]
    return np.array([[-d * r * s2, d * r * c2, 0.0, d * (-qd[0] * s2 + qd[1] * c2)],
                     [d * r * c2, d * r * s2, 0.0, d * (qd[0] * c2 + qd[1] * s2)],
                     [0.0, 0.0, 0.0, 0.0],
                     [d * (qd[0] * s2 - qd[1] * c2), -d * (qd[0] * c2 + qd[1] * s2), 0.0, 0.0]])


def rov_gravity(q):
    return np.array([0.0, 0.0, W_NET, 0.0])


def rov_drag(q, qd, t):
    return -DL * qd - DQ * qd * np.abs(qd)


def rov(params=None):
    """n = 4 (functions): an underwater vehicle in surge, sway, heave (m) and yaw (rad), added mass, drag."""
    return MechanicalPlant.from_functions(
        4, inertia=rov_inertia, coriolis=rov_coriolis, gravity=rov_gravity, external=rov_drag,
        name="rov4", axis_names=("surge", "sway", "heave", "yaw"), axis_units=("m", "m", "m", "rad"),
        working_range=WorkingRange(np.array([-1.0, -1.0, -1.0, -np.pi]), np.array([1.0, 1.0, 1.0, np.pi])),
    )


def bad_inertia(params=None):
    """A user's sign slip: M = -1 (not positive definite)."""
    return MechanicalPlant.from_functions(
        1, inertia=lambda q: np.array([[-1.0]]), coriolis=lambda q, qd: np.zeros((1, 1)),
        gravity=lambda q: np.zeros(1), name="bad-inertia", axis_units=("m",),
        working_range=WorkingRange(np.array([-1.0]), np.array([1.0])),
    )
'''

SCENARIO = """
[plant]
factory = "plants.py:{factory}"

[scenario]
name = "{name}"
description = "{description}"
duration = {duration}
Ts = {Ts}
transient_s = {transient}
q0 = {q0}

[actuator]
tau_max = {tau_max}

[reference]
kind = "constant"

[controllers.mp-adrc]
type = "mp-adrc"
p = {p}
omega0 = {omega0}
beta0 = {beta0}

[controllers.ladrc]
type = "ladrc"
omega0 = {omega0}
omega_c = 10.0
B_hat = "nominal"

[controllers.pd]
type = "pd"
Kp = {Kp}
Kv = {Kv}
tau_d = 2.0e-3
"""


@dataclass(frozen=True)
class Case:
    """One of the user's plants and the settings the suite gives it.

    ``beta0`` is ``k / B_ii(0)`` with ``k = 40 rad/s``; the PD's ``Kp, Kv`` are ``wc^2 / B_ii(0)`` and
    ``2 wc / B_ii(0)`` with ``wc = 10 rad/s`` (critically damped axes of the decoupled model at ``q = 0``).
    """

    name: str
    factory: str
    n: int
    units: tuple[str, ...]
    axes: tuple[str, ...]
    symbolic: bool
    q0: tuple[float, ...]
    tau_max: tuple[float, ...]
    beta0: tuple[float, ...]
    Kp: tuple[float, ...]
    Kv: tuple[float, ...]
    description: str
    vary: str | None  # the parameter a campaign varies (None: a from_functions plant)
    p: float = 10.0
    omega0: float = 200.0
    Ts: float = 1e-3

    @property
    def plant_arg(self) -> str:
        return f"plants.py:{self.factory}"

    def scenario_text(self, duration: float = 0.6) -> str:
        vec = lambda v: "[" + ", ".join(repr(float(x)) for x in v) + "]"  # noqa: E731
        return SCENARIO.format(
            factory=self.factory,
            name=self.name,
            description=self.description,
            duration=duration,
            Ts=self.Ts,
            transient=duration / 3,
            q0=vec(self.q0),
            tau_max=vec(self.tau_max),
            p=self.p,
            omega0=self.omega0,
            beta0=vec(self.beta0),
            Kp=vec(self.Kp),
            Kv=vec(self.Kv),
        )


CASES = {
    "slide": Case(
        name="slide",
        factory="slide",
        n=1,
        units=("m",),
        axes=("carriage",),
        symbolic=True,
        q0=(0.2,),
        tau_max=(40.0,),
        beta0=(100.0,),
        Kp=(250.0,),
        Kv=(50.0,),
        description="A carriage on an inclined rail brought to the start of the rail",
        vary="m",
    ),
    "arm3": Case(
        name="arm3",
        factory="arm3",
        n=3,
        units=("rad",) * 3,
        axes=("shoulder", "elbow", "wrist"),
        symbolic=True,
        q0=(0.3, -0.2, 0.1),
        tau_max=(20.0, 10.0, 3.0),
        beta0=(9.173, 1.891, 0.9),
        Kp=(22.93, 4.727, 2.25),
        Kv=(4.586, 0.9454, 0.45),
        description="A three-joint arm brought down to hang",
        vary="m3",
    ),
    "rov": Case(
        name="rov",
        factory="rov",
        n=4,
        units=("m", "m", "m", "rad"),
        axes=("surge", "sway", "heave", "yaw"),
        symbolic=False,
        q0=(0.3, -0.2, 0.1, 0.5),
        tau_max=(80.0, 80.0, 80.0, 10.0),
        beta0=(1600.0, 2200.0, 2400.0, 120.0),
        Kp=(4000.0, 5500.0, 6000.0, 300.0),
        Kv=(800.0, 1100.0, 1200.0, 60.0),
        description="An underwater vehicle brought back to its station",
        vary=None,
    ),
}


def write_user_folder(folder: Path) -> Path:
    """``plants.py`` and ``NAME-sim.toml`` for every case into ``folder``; returns it."""
    (folder / "plants.py").write_text(PLANTS_PY)
    for case in CASES.values():
        (folder / f"{case.name}-sim.toml").write_text(case.scenario_text())
    return folder


def load_plant(folder: Path, factory: str):
    """The plant ``folder/plants.py:factory`` imported as the user's own module (not through mpadrc)."""
    spec = importlib.util.spec_from_file_location(f"newuser_plants_{abs(hash(str(folder)))}", folder / "plants.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return getattr(module, factory)()


# --------------------------------------------------------------------------- words and units

#: Words of the wing and the paper that text written for another plant must not contain (the disk margin's
#: alpha, Seiler et al. 2020, is not the wing's: :data:`NOT_WING` is removed first).  ``beta0`` (the gain) is
#: one word and does not match ``beta``.
WING = re.compile(
    r"\b(wings?|flap\w*|alpha|beta|gamma|ornithopter|Table [12]|Appendix A|Simulations? [12])\b", re.IGNORECASE
)
NOT_WING = re.compile(r"disk alpha|disk margin \(alpha|alpha \(disk")
#: A radian that is not part of a rate or frequency (rad/s, rad / s) and a newton metre.
RAD_UNIT = re.compile(r"\brad\b(?!\s*/\s*s\b)(?!/s)")
NEWTON_METRE = re.compile(r"\bN m\b|\bN\.m\b|\bNm\b")


def wing_words(text: str) -> list[str]:
    """The wing's words in ``text``."""
    return [m[0] for m in WING.finditer(NOT_WING.sub("", text))]


def unit_slips(text: str, units: tuple[str, ...]) -> list[str]:
    """Lines of ``text`` naming a unit the plant's axes do not have.

    All-metre axes: a radian (outside rad/s) or a newton metre is a slip.  All-radian axes: a metre unit
    (``m`` alone or ``N`` as the effort) in a unit slot is a slip (``"[...] m"``, ``"m / "``, ``" N "``).  Mixed
    axes are checked by the caller against the mixed forms (``m / rad``, ``N / N m``).
    """
    bad = []
    for line in text.splitlines():
        if set(units) == {"m"}:
            if RAD_UNIT.search(line) or NEWTON_METRE.search(line):
                bad.append(line)
        elif set(units) == {"rad"}:
            if re.search(r"\] m\b|\bm / |\] N\b(?! m)|\bN / ", line):
                bad.append(line)
    return bad
