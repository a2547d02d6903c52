"""A linear system A q'' + B q' + C q = 0 with named degrees of freedom (Conceição & Neves eq. 3)."""

from dataclasses import dataclass

import numpy as np

from shiproll.descriptions._checks import matrix
from shiproll.errors import ShiprollInputError

ANTISYMMETRIC = ("sway", "roll", "yaw")
SYMMETRIC = ("surge", "heave", "pitch")
SETS = {"antisymmetric": ANTISYMMETRIC, "symmetric": SYMMETRIC}


@dataclass(frozen=True)
class LinearSystem:
    """Inertia ``mass`` (A), ``damping`` (B) and ``stiffness`` (C) matrices, SI, with dof names.

    The antisymmetric set is q = (integral of v dt, phi, psi): sway, roll, yaw; the symmetric set
    (surge, heave, pitch). A must be invertible.
    """

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    dofs: tuple[str, ...] = ANTISYMMETRIC
    source: str = "LinearSystem"

    def __post_init__(self):
        src = self.source
        a = matrix(self.mass, "mass", src)
        b = matrix(self.damping, "damping", src)
        c = matrix(self.stiffness, "stiffness", src)
        if not (a.shape == b.shape == c.shape):
            raise ShiprollInputError(
                f"{src}: mass, damping and stiffness must have one shape, received {a.shape}, {b.shape}, {c.shape}"
            )
        if len(self.dofs) != a.shape[0]:
            raise ShiprollInputError(f"{src}: dofs: expected {a.shape[0]} names, received {list(self.dofs)}")
        if np.linalg.cond(a) > 1e12:
            raise ShiprollInputError(f"{src}: mass: expected an invertible inertia matrix, received a singular one")
        object.__setattr__(self, "mass", a)
        object.__setattr__(self, "damping", b)
        object.__setattr__(self, "stiffness", c)
        object.__setattr__(self, "dofs", tuple(self.dofs))

    @classmethod
    def from_mapping(cls, m: dict, source: str):
        kind = m.get("set", "antisymmetric")
        if not isinstance(kind, str) or kind not in SETS:
            raise ShiprollInputError(f"{source}: set: expected 'antisymmetric' or 'symmetric', received {kind!r}")
        for key in ("mass", "damping", "stiffness"):
            if key not in m:
                raise ShiprollInputError(f"{source}: missing key {key!r}")
        return cls(m["mass"], m["damping"], m["stiffness"], SETS[kind], source)

    @property
    def neutral(self) -> np.ndarray:
        """Boolean mask of degrees of freedom with no restoring (zero row and column of C)."""
        c = self.stiffness
        return np.all(c == 0, axis=0) & np.all(c == 0, axis=1)
