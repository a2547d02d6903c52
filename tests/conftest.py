import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from shiproll.descriptions import RollShip


def reference_monodromy(c, p, r, period=2 * math.pi, rtol=1e-13):
    """Independent high-accuracy monodromy of y'' + c y' + (p + r cos s) y = 0 by DOP853."""

    def f(s, z):
        k = p + r * math.cos(s)
        return [z[1], -c * z[1] - k * z[0], z[3], -c * z[3] - k * z[2]]

    sol = solve_ivp(f, (0.0, period), [1.0, 0.0, 0.0, 1.0], method="DOP853", rtol=rtol, atol=1e-15)
    return sol.y[:, -1].reshape(2, 2).T


def reference_ship_margin(ratio, h, zeta):
    """|T| - (1 + D) of the ship form, from the DOP853 monodromy."""
    m = reference_monodromy(2 * zeta / ratio, 1 / ratio**2, h / ratio**2)
    return abs(np.trace(m)) - (1 + np.linalg.det(m))


@pytest.fixture
def trawler():
    return RollShip.from_particulars(displacement=170e3, gm=0.37, roll_radius_of_gyration=2.0,
                                     added_inertia_fraction=0.2266, roll_damping_ratio=0.05, c3=-0.9, name="t")
