"""An active U-tank's pump and its controller: the law, its gains, the pump's limits and the measurement
chain (docs/theory.md section 15). Read from a model file's ``[controller]`` table:

    [controller]
    law = "lyapunov"            # "passive" (pump off), "roll-rate", "lyapunov" or "tuning"
    max_pressure = 20000.0      # [Pa] largest pump pressure rise across the duct
    max_flow = 1.0              # [m^3/s] the flow at which the pump can add no more pressure (its curve)
    max_power = 10000.0         # [W] largest |pressure x flow|, driving or braking
    lag = 0.1                   # [s] first-order lag of the pump's pressure behind its command; 0: none
    sample_interval = 0.1       # [s] the controller samples the measured states this often (whole steps of the run)
    delay_samples = 1           # whole samples between a measurement and the command it gives
    gain = 2.0                  # roll-rate: g [s], the tank level asked per roll rate (tau_d = g phi')
    level_gain = 5.0e4          # roll-rate: K_l [Pa/rad], the pump pressure per level error
    level_rate_gain = 3.0e4     # roll-rate: K_d [Pa s/rad], the pump pressure against the level's rate
    damping_gain = 1.0e6        # lyapunov: k [N m s/rad], the roll damping the law asks of the tank
    parametric_bound = 0.0      # lyapunov: the largest roll-stiffness variation it is to dominate [N m/rad]
    boundary_layer = 0.02       # lyapunov: [rad/s] of tanh(phi' / eps) in place of sgn(phi')
    tracking_frequency = 1.5    # lyapunov: [rad/s] of the tank level's tracking of its desired level
    tracking_damping = 0.7      # lyapunov: [-] the same
    tuning_ratio = 1.0          # tuning: the tank's natural frequency over the measured roll frequency
    smoothing = 0.5             # tuning: weight of each new half-period's frequency in the estimate
    dead_band_deg = 0.5         # tuning: a roll swing below this is not measured

Pressures and flows are the pump's: the pressure rise from the starboard to the port side of the duct
(driving the fluid up the port reservoir) and the volume flow through the duct, positive to port.
"""

from dataclasses import dataclass, field, replace

from shiproll.descriptions._checks import integer, no_unknown_keys, number
from shiproll.errors import ShiprollInputError

LAWS = ("passive", "roll-rate", "lyapunov", "tuning")
MAX_DELAY_SAMPLES = 4

#: every law's gains and their defaults (SI; the dead band in degrees as the file gives it)
GAINS = {
    "passive": {},
    "roll-rate": {"gain": 2.0, "level_gain": 5.0e4, "level_rate_gain": 3.0e4},
    "lyapunov": {"damping_gain": 1.0e6, "parametric_bound": 0.0, "boundary_layer": 0.02, "tracking_frequency": 1.5,
                 "tracking_damping": 0.7},
    "tuning": {"tuning_ratio": 1.0, "smoothing": 0.5, "dead_band_deg": 0.5},
}
PUMP_DEFAULTS = {"max_pressure": 2.0e4, "max_flow": 1.0, "max_power": 1.0e4, "lag": 0.1, "sample_interval": 0.1,
                 "delay_samples": 1}
CONTROLLER_KEYS = {"law"} | set(PUMP_DEFAULTS) | {key for gains in GAINS.values() for key in gains}
# the gains that must be > 0 (the others >= 0; smoothing also <= 1)
_POSITIVE = {"boundary_layer", "tracking_frequency", "tracking_damping", "tuning_ratio", "smoothing"}


@dataclass(frozen=True)
class Controller:
    """The pump in the duct of a U-tank and the law that drives it (module docstring for the keys).

    ``law = "passive"`` is the same tank with the pump off: the coupled model then runs the passive tank's
    equations bit for bit. ``gains`` holds the gains given, of any law (so that one file serves every law of
    ``--controller``); :attr:`law_gains` those of the law in use.
    """

    law: str = "passive"
    max_pressure: float = PUMP_DEFAULTS["max_pressure"]
    max_flow: float = PUMP_DEFAULTS["max_flow"]
    max_power: float = PUMP_DEFAULTS["max_power"]
    lag: float = PUMP_DEFAULTS["lag"]
    sample_interval: float = PUMP_DEFAULTS["sample_interval"]
    delay_samples: int = PUMP_DEFAULTS["delay_samples"]
    gains: dict = field(default_factory=dict)
    source: str = "controller"

    def __post_init__(self):
        src = self.source
        if self.law not in LAWS:
            raise ShiprollInputError(f"{src}: law: expected one of {list(LAWS)}, received {self.law!r}")
        for key in ("max_pressure", "max_flow", "max_power", "sample_interval"):
            object.__setattr__(self, key, number(getattr(self, key), key, src, gt=0))
        object.__setattr__(self, "lag", number(self.lag, "lag", src, ge=0))
        delay = integer(self.delay_samples, "delay_samples", src, ge=0)
        if delay > MAX_DELAY_SAMPLES:
            raise ShiprollInputError(f"{src}: delay_samples: expected at most {MAX_DELAY_SAMPLES} samples (a longer "
                                     f"delay: a longer sample_interval), received {delay}")
        object.__setattr__(self, "delay_samples", delay)
        known = {key for gains in GAINS.values() for key in gains}
        unknown = sorted(set(self.gains) - known)
        if unknown:
            raise ShiprollInputError(f"{src}: {unknown[0]}: not a gain of any law; the gains are {sorted(known)}")
        gains = {}
        for key, value in self.gains.items():
            if key == "smoothing":
                gains[key] = number(value, key, src, gt=0, le=1)
            elif key in _POSITIVE:
                gains[key] = number(value, key, src, gt=0)
            else:
                gains[key] = number(value, key, src, ge=0)
        object.__setattr__(self, "gains", gains)

    @property
    def active(self) -> bool:
        return self.law != "passive"

    @property
    def law_gains(self) -> dict:
        """The gains of the law in use: those given, the others at their defaults."""
        return {key: self.gains.get(key, default) for key, default in GAINS[self.law].items()}

    def with_law(self, law: str, source: str = "--controller") -> "Controller":
        """The same pump and gains with another law (a file may give the gains of every law)."""
        if law not in LAWS:
            raise ShiprollInputError(f"{source}: expected one of {list(LAWS)}, received {law!r}")
        return replace(self, law=law)

    def with_values(self, source: str = "controller", **values) -> "Controller":
        """The controller with some pump settings or gains changed (a design's or a sweep's)."""
        pump = {k: v for k, v in values.items() if k in PUMP_DEFAULTS}
        gains = {k: v for k, v in values.items() if k not in PUMP_DEFAULTS}
        return replace(self, gains={**self.gains, **gains}, source=source, **pump)

    def as_dict(self) -> dict:
        """The controller as a flat mapping (the provenance of a result): the pump and the law's gains."""
        return {"law": self.law, **{k: getattr(self, k) for k in PUMP_DEFAULTS}, **self.law_gains}


def controller_from_mapping(table: dict, source: str) -> Controller:
    """A ``Controller`` from a model file's ``[controller]`` table (``source`` names it in errors)."""
    if not isinstance(table, dict):
        raise ShiprollInputError(f"{source}: expected a table, received {table!r}")
    no_unknown_keys(table, CONTROLLER_KEYS, source)
    law = table.get("law", "passive")
    if law not in LAWS:
        raise ShiprollInputError(f"{source}: law: expected one of {list(LAWS)}, received {law!r}")
    pump = {k: table[k] for k in PUMP_DEFAULTS if k in table}
    gains = {k: v for k, v in table.items() if k != "law" and k not in PUMP_DEFAULTS}
    return Controller(law, gains=gains, source=source, **pump)
