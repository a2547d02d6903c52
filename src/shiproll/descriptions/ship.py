"""The ship in roll: mass, inertia, damping, metacentric height and the righting-arm curve."""

import math
from dataclasses import dataclass, field

import numpy as np

from shiproll.descriptions._checks import damping_ratio, exactly_one, number, under_a_tonne
from shiproll.descriptions.constants import GRAVITY
from shiproll.errors import ShiprollInputError


@dataclass(frozen=True)
class GZTable:
    """A tabulated righting-arm curve GZ(phi) for phi >= 0, extended as an odd function.

    Parameters
    ----------
    heel : 1-D array
        Heel angles [rad], strictly increasing, starting at 0.
    gz : 1-D array
        Righting arm [m] at each angle; gz[0] must be 0 (upright, symmetric hull).
    source : str
        Where the table came from (file name), for messages and provenance.
    """

    heel: np.ndarray
    gz: np.ndarray
    source: str = "GZTable"

    def __post_init__(self):
        heel = np.asarray(self.heel, dtype=float)
        gz = np.asarray(self.gz, dtype=float)
        src = self.source
        if heel.ndim != 1 or heel.shape != gz.shape or heel.size < 4:
            raise ShiprollInputError(f"{src}: expected at least 4 (heel, gz) pairs, received {heel.size}")
        if not (np.all(np.isfinite(heel)) and np.all(np.isfinite(gz))):
            raise ShiprollInputError(f"{src}: expected finite heel and gz values, received NaN or inf")
        if heel[0] != 0.0 or gz[0] != 0.0:
            raise ShiprollInputError(f"{src}: expected the first row at heel 0 with gz 0, received ({heel[0]}, {gz[0]})")
        if np.any(np.diff(heel) <= 0):
            raise ShiprollInputError(f"{src}: expected strictly increasing heel angles")
        object.__setattr__(self, "heel", heel)
        object.__setattr__(self, "gz", gz)


@dataclass(frozen=True)
class RollShip:
    """A ship rolling about its longitudinal axis (single degree of freedom, Conceição & Neves eqs. 7, 11).

    Parameters
    ----------
    displacement : float
        Mass displacement [kg] (the weight is displacement * g = rho g V).
    gm : float
        Calm-water metacentric height GM [m]. GM <= 0 is allowed: the ship is then statically
        unstable in roll (Conceição & Neves eq. 5) and has no roll natural frequency.
    roll_inertia : float
        Dry roll moment of inertia I_x [kg m^2] (> 0).
    added_roll_inertia : float
        Added roll inertia -K_pdot [kg m^2] (>= 0).
    roll_damping : float
        Linear roll damping -K_p [N m s/rad] (>= 0): the damping moment is -roll_damping * p.
    quadratic_roll_damping : float
        Quadratic roll damping [N m s^2/rad^2] (>= 0): moment -b2 p |p|.
    c3, c5 : float
        Righting-arm polynomial GZ = GM (phi + c3 phi^3 + c5 phi^5) (Conceição & Neves eq. 11) [rad^-2, rad^-4].
    gz_table : GZTable or None
        A tabulated GZ curve; when given it replaces the polynomial (GM is then its slope at 0).
    name : str
        Free text for provenance.
    """

    displacement: float
    gm: float
    roll_inertia: float
    added_roll_inertia: float = 0.0
    roll_damping: float = 0.0
    quadratic_roll_damping: float = 0.0
    c3: float = 0.0
    c5: float = 0.0
    gz_table: GZTable | None = field(default=None, repr=False)
    name: str = "ship"

    def __post_init__(self):
        src = "RollShip"
        for key, bounds in (
            ("displacement", {"gt": 0}),
            ("gm", {}),
            ("roll_inertia", {"gt": 0}),
            ("added_roll_inertia", {"ge": 0}),
            ("roll_damping", {"ge": 0}),
            ("quadratic_roll_damping", {"ge": 0}),
            ("c3", {}),
            ("c5", {}),
        ):
            object.__setattr__(self, key, number(getattr(self, key), key, src, **bounds))

    @classmethod
    def from_particulars(
        cls,
        *,
        displacement,
        gm,
        roll_inertia=None,
        roll_radius_of_gyration=None,
        added_roll_inertia=None,
        added_inertia_fraction=None,
        roll_damping=None,
        roll_damping_ratio=None,
        quadratic_roll_damping=0.0,
        c3=0.0,
        c5=0.0,
        gz_table=None,
        name="ship",
        source="RollShip",
        displacement_checked=False,
    ):
        """Build from the quantities a naval architect usually has.

        Give exactly one of ``roll_inertia`` [kg m^2] / ``roll_radius_of_gyration`` [m];
        at most one of ``added_roll_inertia`` [kg m^2] / ``added_inertia_fraction`` [-] (of I_x);
        at most one of ``roll_damping`` [N m s/rad] / ``roll_damping_ratio`` [-] (of critical,
        with the calm-water GM; needs GM > 0). ``displacement_checked``: the displacement comes from a
        hull loading already checked against its hull (``descriptions.hull.check_loading``), so a
        displacement under a tonne is not said twice.
        """
        given = dict(
            roll_inertia=roll_inertia,
            roll_radius_of_gyration=roll_radius_of_gyration,
            added_roll_inertia=added_roll_inertia,
            added_inertia_fraction=added_inertia_fraction,
            roll_damping=roll_damping,
            roll_damping_ratio=roll_damping_ratio,
        )
        mass = number(displacement, "displacement", source, gt=0)
        if not displacement_checked:
            under_a_tonne(mass, "displacement", source)
        gm = number(gm, "gm", source)
        if exactly_one(given, ("roll_inertia", "roll_radius_of_gyration"), source) == "roll_inertia":
            inertia = number(roll_inertia, "roll_inertia", source, gt=0)
        else:
            inertia = mass * number(roll_radius_of_gyration, "roll_radius_of_gyration", source, gt=0) ** 2
        added = 0.0
        which = exactly_one(given, ("added_roll_inertia", "added_inertia_fraction"), source, required=False)
        if which == "added_roll_inertia":
            added = number(added_roll_inertia, "added_roll_inertia", source, ge=0)
        elif which == "added_inertia_fraction":
            added = inertia * number(added_inertia_fraction, "added_inertia_fraction", source, ge=0)
        damping = 0.0
        which = exactly_one(given, ("roll_damping", "roll_damping_ratio"), source, required=False)
        if which == "roll_damping":
            damping = number(roll_damping, "roll_damping", source, ge=0)
        elif which == "roll_damping_ratio":
            zeta = damping_ratio(roll_damping_ratio, "roll_damping_ratio", source)
            if gm <= 0:
                raise ShiprollInputError(
                    f"{source}: roll_damping_ratio needs gm > 0 (critical damping is undefined), "
                    f"received gm = {gm!r}; give roll_damping [N m s/rad] instead"
                )
            damping = 2.0 * zeta * math.sqrt((inertia + added) * mass * GRAVITY * gm)
        return cls(
            displacement=mass,
            gm=gm,
            roll_inertia=inertia,
            added_roll_inertia=added,
            roll_damping=damping,
            quadratic_roll_damping=number(quadratic_roll_damping, "quadratic_roll_damping", source, ge=0),
            c3=number(c3, "c3", source),
            c5=number(c5, "c5", source),
            gz_table=gz_table,
            name=name,
        )

    @property
    def weight(self) -> float:
        """Delta = rho g V [N]."""
        return self.displacement * GRAVITY

    @property
    def total_inertia(self) -> float:
        """I_x - K_pdot [kg m^2]."""
        return self.roll_inertia + self.added_roll_inertia

    @property
    def roll_stiffness(self) -> float:
        """c44 = rho g V GM [N m/rad]."""
        return self.weight * self.gm

    @property
    def statically_stable(self) -> bool:
        """Conceição & Neves eq. 5: K_phi < 0, i.e. GM > 0."""
        return self.gm > 0

    @property
    def natural_frequency(self) -> float:
        """Roll natural frequency omega_4 [rad/s] (Conceição & Neves eq. 8c); NaN when GM <= 0."""
        if self.gm <= 0:
            return math.nan
        return math.sqrt(self.roll_stiffness / self.total_inertia)

    @property
    def damping_ratio(self) -> float:
        """Linear roll damping ratio zeta = -K_p / (2 sqrt((I_x - K_pdot) c44)); NaN when GM <= 0."""
        if self.gm <= 0:
            return math.nan
        return self.roll_damping / (2.0 * math.sqrt(self.total_inertia * self.roll_stiffness))
