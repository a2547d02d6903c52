"""The coupled ship of Neves et al. (2007) and the model files that describe it.

One description serves every model kind the coupled machinery runs:

- ``roll-mathieu``: one degree of freedom, roll with GM varying with the wave,
  phi'' + 2 zeta w4 phi' + w4^2 (1 + (dGM / GM) cos(w_e t)) phi = 0 (Conceição & Neves eq. 7),
  dGM = ``gm_variation_per_amplitude`` * A_w;
- ``roll-tank``: the same roll with the U-tank of Ribeiro e Silva et al. (2011) eqs. 1-2 coupled to it;
- ``heave-roll-pitch``: the hull's heave, roll and pitch with the hull's exact hydrostatic restoring
  (or the third-order Neves-Rodriguez restoring of Neves et al. 2007), radiation from the hull's
  hydrodynamic table;
- ``heave-roll-pitch-tank``: the same with the tank (Neves et al. 2007 eqs. 5, 8-1 ... 8-4).

A model file is a TOML file with the sections below (unknown sections and keys are errors):

[model]      kind (one of the four above), restoring = "exact" (default: the hull's own, turned about
             G, with Smith's decay) | "neves-rodriguez" (the paper's third-order form fitted to it;
             "polynomial", its old name, is accepted with a warning)
             radiation = "salvesen-tuck-faltinsen" (default: the heave-pitch forward-speed terms of
             Salvesen, Tuck & Faltinsen 1970 at Fn > 0) | "zero-speed" (the table's coefficients as they are)
[ship]       for the hull kinds: as in a study file with ``hull`` (see ``shiproll.descriptions.files``),
             plus pitch_radius_of_gyration [m] (dry), hydrodynamics (a NetCDF table; default the
             bundled one for the default ship's loading, else computed with Capytaine, extra bem),
             cubic_roll_damping [N m s^3/rad^3]; roll damping: roll_damping = "ikeda" (the default
             when no damping is given: the simplified Ikeda estimate of the hull at the run's speed,
             B1 + B2 phi'|phi'| + B3 phi'^3, docs/theory.md section 11.8) or given explicitly by
             roll_damping [N m s/rad] | roll_damping_ratio [-], quadratic_roll_damping,
             cubic_roll_damping;
             for the roll kinds: natural_frequency [rad/s], damping_ratio [-], gm [m],
             gm_variation_per_amplitude [m of dGM per m of wave amplitude], displacement [kg]
             (needed with a tank), c3 [-] (GZ = GM (phi + c3 phi^3)), capsize_angle_deg
[tank]       a U-tank as in a study file (``shiproll.descriptions.tank``), with longitudinal_position
             L_x [m forward of G] and duct_height_above_roll_axis L_z [m above G]; and head_loss K [-],
             friction_factor [-], pump_power [W], pressure_difference [Pa] (Neves et al. 2007 eq. 5,
             zero by default: a passive tank)
[controller] an active tank: the pump in the duct and its law (``shiproll.descriptions.controller``:
             law, the pump's limits, sampling and delay, the gains); none: the passive tank
[waves]      froude_number [-] | speed_kn [kn], heading_deg (180 head seas, 0 following),
             frequency_ratio (w_e / w4) [-], amplitude [m]
[simulation] duration [s] (a single run), periods (encounter periods of each map point),
             steps_per_period, record_periods, initial_heel_deg, capsize_angle_deg
[map]        frequency_ratio = [lo, hi, n], wave_amplitude = [lo, hi, n]
"""

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from shiproll.descriptions._checks import _where, damping_ratio, integer, no_unknown_keys, number, ship_speed
from shiproll.descriptions.constants import GRAVITY
from shiproll.descriptions.controller import CONTROLLER_KEYS, Controller, controller_from_mapping
from shiproll.descriptions.files import KNOT, SHIP_KEYS, HullShip, read_toml, ship_from_mapping
from shiproll.descriptions.ship import RollShip
from shiproll.descriptions.tank import TANK_KEYS, UTank
from shiproll.errors import ShiprollInputError, warn

MODEL_KINDS = ("roll-mathieu", "roll-tank", "heave-roll-pitch", "heave-roll-pitch-tank")
HULL_KINDS = ("heave-roll-pitch", "heave-roll-pitch-tank")
TANK_KINDS = ("roll-tank", "heave-roll-pitch-tank")
RESTORING = ("exact", "neves-rodriguez")
# the old name of the third-order form, accepted with a warning
DEPRECATED_RESTORING = {"polynomial": "neves-rodriguez"}


def restoring_name(value, source: str) -> str:
    """The restoring of ``value`` (one of RESTORING, or a deprecated alias: its new name, with a
    one-line warning naming it); a one-line error naming ``source`` for anything else."""
    if value in DEPRECATED_RESTORING:
        new = DEPRECATED_RESTORING[value]
        warn(f"{source}: restoring = {value!r} is deprecated, use {new!r} (the name of the third-order model)")
        return new
    if value not in RESTORING:
        raise ShiprollInputError(f"{source}: restoring: expected one of {list(RESTORING)}, received {value!r}")
    return value


HEAD_SEAS_DEG, FOLLOWING_SEAS_DEG = 180.0, 0.0
STARTS = ("rest", "balanced")
# heave-pitch radiation and diffraction at forward speed (shiproll.models.forward_speed)
RADIATION = ("salvesen-tuck-faltinsen", "zero-speed")
RADIATION_DEFAULT = RADIATION[0]

MODEL_KEYS = {"kind", "restoring", "radiation"}
HULL_SHIP_KEYS = SHIP_KEYS | {"pitch_radius_of_gyration", "hydrodynamics", "cubic_roll_damping"}
IKEDA = "ikeda"  # roll_damping = "ikeda": the hull's simplified Ikeda estimate at the run's speed
GIVEN_DAMPING_KEYS = ("roll_damping", "roll_damping_ratio", "quadratic_roll_damping", "cubic_roll_damping")
ROLL_SHIP_KEYS = {"natural_frequency", "damping_ratio", "gm", "gm_variation_per_amplitude", "displacement", "c3",
                  "capsize_angle_deg", "name"}
TANK_EXTRA_KEYS = {"head_loss", "friction_factor", "pump_power", "pressure_difference"}
WAVE_KEYS = {"froude_number", "speed_kn", "heading_deg", "frequency_ratio", "amplitude"}
SIMULATION_KEYS = {"duration", "periods", "steps_per_period", "record_periods", "initial_heel_deg", "capsize_angle_deg"}
MAP_KEYS = {"frequency_ratio", "wave_amplitude"}
SECTIONS = {"model": MODEL_KEYS, "tank": TANK_KEYS | TANK_EXTRA_KEYS, "waves": WAVE_KEYS,
            "simulation": SIMULATION_KEYS, "map": MAP_KEYS, "controller": CONTROLLER_KEYS}


@dataclass(frozen=True)
class TankPlacement:
    """A U-tank in the ship: its centre ``lx`` [m] forward of G, its duct centreline ``lz`` [m] above G,
    and the inputs of the fluid equation (Neves et al. 2007 eq. 5) that make it more than a passive
    tank with linear damping: ``head_loss`` K [-], ``friction_factor`` [-] of the wall shear,
    ``pump_power`` E [W] and ``pressure_difference`` of the air spaces [Pa]; all zero by default."""

    tank: UTank
    lx: float = 0.0
    lz: float = 0.0
    head_loss: float = 0.0
    friction_factor: float = 0.0
    pump_power: float = 0.0
    pressure_difference: float = 0.0
    controller: Controller | None = None

    def __post_init__(self):
        src = self.tank.name
        for key in ("lx", "lz", "pump_power", "pressure_difference"):
            object.__setattr__(self, key, number(getattr(self, key), key, src))
        for key in ("head_loss", "friction_factor"):
            object.__setattr__(self, key, number(getattr(self, key), key, src, ge=0))
        if self.controller is not None and not isinstance(self.controller, Controller):
            raise ShiprollInputError(f"{src}: controller: expected a Controller or None, received "
                                     f"{type(self.controller).__name__}")

    @classmethod
    def of(cls, tank: UTank, **extras) -> "TankPlacement":
        """The placement a tank description gives: L_x its longitudinal position, L_z its duct height above G."""
        return cls(tank, tank.longitudinal_position, tank.duct_height_above_roll_axis, **extras)

    @property
    def extras(self) -> dict:
        return {k: getattr(self, k) for k in ("head_loss", "friction_factor", "pump_power", "pressure_difference",
                                              "controller")}

    @property
    def active(self) -> bool:
        """Whether a controller drives a pump in the duct (``shiproll.models.active_tank``)."""
        return self.controller is not None and self.controller.active


@dataclass(frozen=True)
class MathieuRoll:
    """Roll alone with GM varying with the wave (the ``roll-mathieu`` and ``roll-tank`` kinds).

    ``gm_variation_per_amplitude`` [m/m]: the first-harmonic dGM per metre of wave amplitude, so that
    a map over wave amplitude is a map over the Mathieu parameter h = dGM / GM. ``displacement`` [kg]
    sizes the roll inertia (Delta g GM / w4^2) for the coupling with a tank. GZ = GM (phi + c3 phi^3);
    ``capsize_angle`` [rad] ends a run (default: the angle of vanishing stability sqrt(-1/c3) when
    c3 < 0, else none).
    """

    natural_frequency: float
    damping_ratio: float
    gm: float
    gm_variation_per_amplitude: float
    displacement: float | None = None
    c3: float = 0.0
    capsize_angle: float | None = None
    name: str = "roll"

    def __post_init__(self):
        src = self.name
        object.__setattr__(self, "natural_frequency", number(self.natural_frequency, "natural_frequency", src, gt=0))
        object.__setattr__(self, "damping_ratio", damping_ratio(self.damping_ratio, "damping_ratio", src))
        object.__setattr__(self, "gm", number(self.gm, "gm", src, gt=0))
        object.__setattr__(self, "gm_variation_per_amplitude",
                           number(self.gm_variation_per_amplitude, "gm_variation_per_amplitude", src, ge=0))
        object.__setattr__(self, "c3", number(self.c3, "c3", src))
        if self.displacement is not None:
            object.__setattr__(self, "displacement", number(self.displacement, "displacement", src, gt=0))
        if self.capsize_angle is None and self.c3 < 0:
            object.__setattr__(self, "capsize_angle", math.sqrt(-1.0 / self.c3))

    def roll_ship(self) -> RollShip:
        """The dimensional ship (needs ``displacement``): inertia Delta g GM / w4^2, linear damping from zeta."""
        if self.displacement is None:
            raise ShiprollInputError(f"{self.name}: displacement: needed with a tank (it sizes the roll inertia)")
        stiffness = self.displacement * GRAVITY * self.gm
        inertia = stiffness / self.natural_frequency**2
        return RollShip(displacement=self.displacement, gm=self.gm, roll_inertia=inertia,
                        roll_damping=2 * self.damping_ratio * math.sqrt(inertia * stiffness), c3=self.c3, name=self.name)


@dataclass(frozen=True)
class HullModelShip:
    """A [ship] of the hull kinds before its hydrostatics are computed: the study-file ship
    (``HullShip``) with the pitch radius of gyration, the hydrodynamic table's path (None: the
    bundled table of the default hull), the cubic roll damping and where the roll damping comes
    from: ``roll_damping`` "ikeda" (the hull's simplified Ikeda estimate at the run's speed; the
    particulars then hold no damping) or "given" (the file's roll_damping | roll_damping_ratio,
    quadratic_roll_damping and cubic_roll_damping)."""

    ship: HullShip
    pitch_radius_of_gyration: float
    hydrodynamics: Path | None = None
    cubic_roll_damping: float = 0.0
    roll_damping: str = IKEDA


@dataclass(frozen=True)
class Encounter:
    """Where the ship meets the wave: Froude number, heading (pi head seas, 0 following), w_e / w4
    and wave amplitude [m]."""

    froude_number: float = 0.3
    heading: float = math.pi
    frequency_ratio: float = 2.0
    amplitude: float = 0.5


@dataclass(frozen=True)
class RunSettings:
    """A single run lasts ``duration`` [s] (None: ``periods`` encounter periods); map points run
    ``periods`` encounter periods of ``steps_per_period`` RK4 steps and take their steady amplitudes
    over the last ``record_periods``; None takes the integrator's defaults
    (``shiproll.solvers.settings.FIXED_STEP``). The roll starts from ``initial_heel`` [rad] (0: none,
    a single run of heave and pitch alone; a map needs a disturbance), at rest; heave and pitch
    from ``start``: ``"rest"`` (G at ``initial_heave`` [m] above its calm height, no pitch) or
    ``"balanced"`` (the heave and pitch at which the model's restoring holds the ship heeled to
    ``initial_heel`` in calm water). ``capsize_angle`` [rad] ends a run (None: the model's own, the
    angle of vanishing stability)."""

    duration: float | None = None
    periods: int | None = None
    steps_per_period: int | None = None
    record_periods: int | None = None
    initial_heel: float = math.radians(2.0)
    capsize_angle: float | None = None
    initial_heave: float = 0.0
    start: str = "rest"

    def __post_init__(self):
        if self.steps_per_period is not None and self.steps_per_period < 8:
            raise ShiprollInputError(f"steps_per_period: expected at least 8, received {self.steps_per_period}")
        if self.start not in STARTS:
            raise ShiprollInputError(f"start: expected one of {list(STARTS)}, received {self.start!r}")
        if not math.isfinite(self.initial_heave):
            raise ShiprollInputError(f"initial_heave: expected a finite heave [m], received {self.initial_heave!r}")
        if self.start == "balanced" and self.initial_heave != 0:
            raise ShiprollInputError(f"initial_heave: a balanced start sets the heave itself; give one of a balanced start "
                                     f"and an initial heave, received both ({self.initial_heave:g} m)")


@dataclass(frozen=True)
class Axis:
    """An evenly spaced axis lo:hi:n (n = 1 gives lo alone)."""

    lo: float
    hi: float
    n: int

    @property
    def values(self) -> np.ndarray:
        return np.linspace(self.lo, self.hi, self.n)


MAX_AXIS_POINTS = 10_000  # an axis of a map or a scan: 10^9 asked for 8 GB before any work


def parse_axis(value, name: str, source: str, *, ge: float | None = None, gt: float | None = None) -> Axis:
    """``[lo, hi, n]`` (a file) or ``"lo:hi:n"`` (a flag) with 1 <= n <= :data:`MAX_AXIS_POINTS` and
    lo <= hi (lo == hi needs n == 1)."""
    parts = value.split(":") if isinstance(value, str) else value
    if not isinstance(parts, (list, tuple)) or len(parts) != 3:
        raise ShiprollInputError(f"{source}: {name}: expected LO:HI:N, received {value!r}")
    try:
        lo, hi = (float(p) for p in parts[:2])
        n = int(parts[2]) if not isinstance(parts[2], float) or parts[2].is_integer() else math.nan
    except (TypeError, ValueError):
        raise ShiprollInputError(f"{source}: {name}: expected numbers LO:HI:N, received {value!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ShiprollInputError(f"{source}: {name}: expected finite LO and HI, received {value!r}")
    if not isinstance(n, int) or n < 1:
        raise ShiprollInputError(f"{source}: {name}: expected N >= 1 points, received {parts[2]!r}")
    if n > MAX_AXIS_POINTS:
        raise ShiprollInputError(f"{source}: {name}: expected N <= {MAX_AXIS_POINTS} points, received {parts[2]!r}")
    if lo > hi:
        raise ShiprollInputError(f"{source}: {name}: expected LO <= HI, received {lo:g} > {hi:g}")
    if lo == hi and n > 1:
        raise ShiprollInputError(f"{source}: {name}: LO = HI = {lo:g} is one point; give N = 1, received {n}")
    if ge is not None and lo < ge:
        raise ShiprollInputError(f"{source}: {name}: expected values >= {ge:g}, received {lo:g}")
    if gt is not None and lo <= gt:
        raise ShiprollInputError(f"{source}: {name}: expected values > {gt:g}, received {lo:g}")
    return Axis(lo, hi, n)


DEFAULT_GRID = (Axis(1.5, 3.0, 31), Axis(0.05, 1.0, 20))


@dataclass(frozen=True)
class ModelFile:
    """The validated contents of a model file (module docstring)."""

    path: Path
    kind: str
    ship: HullModelShip | MathieuRoll
    tank: TankPlacement | None = None
    restoring: str = "exact"
    encounter: Encounter = Encounter()
    run: RunSettings = RunSettings()
    grid: tuple = field(default=DEFAULT_GRID)
    radiation: str = RADIATION_DEFAULT


def _section(data: dict, name: str, path: Path, keys) -> dict:
    value = data.get(name, {})
    if not isinstance(value, dict):
        raise ShiprollInputError(f"{path}: [{name}] must be a table, received {value!r}")
    no_unknown_keys(value, keys, f"{path} [{name}]")
    return value


def _encounter(m: dict, source: str) -> tuple[Encounter, object]:
    if "froude_number" in m and "speed_kn" in m:
        raise ShiprollInputError(f"{source}: give one of froude_number, speed_kn, received both")
    heading = number(m.get("heading_deg", HEAD_SEAS_DEG), "heading_deg", source)
    if heading not in (HEAD_SEAS_DEG, FOLLOWING_SEAS_DEG):
        raise ShiprollInputError(f"{source}: heading_deg: expected 180 (head seas) or 0 (following seas), received {heading:g}")
    froude = number(m.get("froude_number", 0.3), "froude_number", source, ge=0, lt=1)
    return Encounter(froude, math.radians(heading), number(m.get("frequency_ratio", 2.0), "frequency_ratio", source, gt=0),
                     number(m.get("amplitude", 0.5), "amplitude", source, ge=0)), m.get("speed_kn")


def load_model_file(path) -> ModelFile:
    """Read and validate a model file (module docstring). A hull kind's ship keeps its hull file
    unresolved: ``shiproll.studies.coupled`` computes its hydrostatics and coefficients."""
    path = Path(path)
    return model_from_mapping(read_toml(path), path)


def model_from_mapping(data: dict, path: Path) -> ModelFile:
    """Validate the parsed TOML tables of a model file; ``path`` names it in errors and anchors its
    relative paths (hull, hydrodynamics)."""
    path = Path(path)
    unknown = sorted(set(data) - set(SECTIONS) - {"ship"})
    if unknown:
        raise ShiprollInputError(f"{path}: unknown section [{unknown[0]}]; expected one of {sorted(SECTIONS | {'ship': 0})}")
    if "model" not in data:  # an empty file, or a study or sweep file given where a model file is expected
        raise ShiprollInputError(f"{path}: missing section [model]; expected a model file with [model] kind = one of "
                                 f"{list(MODEL_KINDS)} ('shiproll presets export trawler DIR --kind \"coupled model\"' "
                                 "writes one)")
    model = _section(data, "model", path, MODEL_KEYS)
    kind = model.get("kind")
    if kind not in MODEL_KINDS:
        raise ShiprollInputError(f"{path} [model]: kind: expected one of {list(MODEL_KINDS)}, received {kind!r}")
    restoring = restoring_name(model.get("restoring", "exact"), f"{path} [model]")
    radiation = model.get("radiation", RADIATION_DEFAULT)
    if radiation not in RADIATION:
        raise ShiprollInputError(f"{path} [model]: radiation: expected one of {list(RADIATION)}, received {radiation!r}")
    ship_keys = HULL_SHIP_KEYS if kind in HULL_KINDS else ROLL_SHIP_KEYS
    m = _section(data, "ship", path, ship_keys)
    source = f"{path} [ship]"
    if kind in HULL_KINDS:
        if "hull" not in m:
            raise ShiprollInputError(f"{source}: missing key 'hull' (the {kind} model needs the hull form)")
        if "pitch_radius_of_gyration" not in m:
            raise ShiprollInputError(f"{source}: missing key 'pitch_radius_of_gyration'")
        extra = {k: m[k] for k in ("pitch_radius_of_gyration", "hydrodynamics", "cubic_roll_damping") if k in m}
        damping = _roll_damping_choice(m, source)
        if damping == IKEDA:
            extra["roll_damping"] = m.get("roll_damping")
        base = ship_from_mapping({k: v for k, v in m.items() if k not in extra}, source, path.parent, default_name=path.stem)
        hydro = extra.get("hydrodynamics")
        if hydro is not None and not isinstance(hydro, str):
            raise ShiprollInputError(f"{source}: hydrodynamics: expected the path of a NetCDF table, received {hydro!r}")
        ship = HullModelShip(base, number(extra["pitch_radius_of_gyration"], "pitch_radius_of_gyration", source, gt=0),
                             None if hydro is None else path.parent / hydro,
                             number(extra.get("cubic_roll_damping", 0.0), "cubic_roll_damping", source, ge=0), damping)
    else:
        for key in ("natural_frequency", "damping_ratio", "gm", "gm_variation_per_amplitude"):
            if key not in m:
                raise ShiprollInputError(f"{source}: missing key {key!r}")
        angle = m.get("capsize_angle_deg")
        ship = MathieuRoll(m["natural_frequency"], m["damping_ratio"], m["gm"], m["gm_variation_per_amplitude"],
                           m.get("displacement"), m.get("c3", 0.0),
                           None if angle is None else math.radians(number(angle, "capsize_angle_deg", source, gt=0, le=180)),
                           name=str(m.get("name", path.stem)))
    t = _section(data, "tank", path, TANK_KEYS | TANK_EXTRA_KEYS)
    tank = None
    if kind in TANK_KINDS:
        if not t:
            raise ShiprollInputError(f"{path}: missing section [tank] (the {kind} model has a tank)")
        extras = {k: t[k] for k in TANK_EXTRA_KEYS if k in t}
        if "controller" in data:
            extras["controller"] = controller_from_mapping(data["controller"], f"{path} [controller]")
        tank = TankPlacement.of(UTank.from_mapping({k: v for k, v in t.items() if k not in extras}, f"{path} [tank]"), **extras)
        if kind == "roll-tank":
            ship.roll_ship()  # a roll-tank ship needs its displacement: say so now
    elif t:
        raise ShiprollInputError(f"{path}: [tank] is given but the {kind} model has no tank; use kind = '{kind}-tank' "
                                 "or 'roll-tank', or remove [tank]")
    elif "controller" in data:
        raise ShiprollInputError(f"{path}: [controller] is given but the {kind} model has no tank for its pump; use "
                                 f"kind = '{kind}-tank' or 'roll-tank', or remove [controller]")
    w = _section(data, "waves", path, WAVE_KEYS)
    encounter, speed_kn = _encounter(w, f"{path} [waves]")
    s = _section(data, "simulation", path, SIMULATION_KEYS)
    src = f"{path} [simulation]"
    angle = s.get("capsize_angle_deg")
    if s.get("initial_heel_deg", 2.0) == 0:  # the file serves the maps, which need a disturbance
        raise ShiprollInputError(f"{src}: initial_heel_deg: expected a nonzero roll disturbance (upright stays upright; "
                                 "'shiproll simulate --initial-heel-deg 0' runs heave and pitch alone), received 0")
    run = RunSettings(
        duration=number(s["duration"], "duration", src, gt=0) if "duration" in s else None,
        periods=integer(s["periods"], "periods", src, ge=2) if "periods" in s else None,
        steps_per_period=integer(s["steps_per_period"], "steps_per_period", src, ge=8) if "steps_per_period" in s else None,
        record_periods=integer(s["record_periods"], "record_periods", src, ge=1) if "record_periods" in s else None,
        initial_heel=math.radians(number(s.get("initial_heel_deg", 2.0), "initial_heel_deg", src)),
        capsize_angle=None if angle is None else math.radians(number(angle, "capsize_angle_deg", src, gt=0, le=180)),
    )
    g = _section(data, "map", path, MAP_KEYS)
    grid = (parse_axis(g["frequency_ratio"], "frequency_ratio", f"{path} [map]", gt=0) if "frequency_ratio" in g else DEFAULT_GRID[0],
            parse_axis(g["wave_amplitude"], "wave_amplitude", f"{path} [map]", ge=0) if "wave_amplitude" in g else DEFAULT_GRID[1])
    out = ModelFile(path, kind, ship, tank, restoring, encounter, run, grid, radiation)
    if speed_kn is not None:
        out = with_speed_kn(out, speed_kn, f"{path} [waves]")
    return out


def _roll_damping_choice(m: dict, source: str) -> str:
    """"ikeda" or "given": the hull's estimate unless the [ship] gives a damping (roll_damping as a
    number, roll_damping_ratio, quadratic_roll_damping or cubic_roll_damping); roll_damping = "ikeda"
    says the default explicitly and takes no other damping key with it."""
    value = m.get("roll_damping")
    given = [k for k in GIVEN_DAMPING_KEYS if k in m and not (k == "roll_damping" and isinstance(value, str))]
    if isinstance(value, str):
        if value != IKEDA:
            raise ShiprollInputError(f"{source}: roll_damping: expected \"{IKEDA}\" (the hull's simplified Ikeda "
                                     f"estimate) or a number [N m s/rad], received {value!r}")
        if given:
            raise ShiprollInputError(f"{source}: roll_damping = \"{IKEDA}\" takes its damping from the hull; give "
                                     f"one of it and {', '.join(given)}, received both")
        return IKEDA
    return "given" if given else IKEDA


def froude_of_speed_kn(model: ModelFile, speed_kn, source: str | None, key: str = "speed_kn",
                       froude_key: str = "froude_number") -> float:
    """The Froude number U / sqrt(g L) of a speed ``speed_kn`` [kn] on the model's hull (L its offsets'
    length, as the model's speed terms take it); ``key`` names the value in errors (a file key or a flag),
    ``froude_key`` the way to give the speed without a hull."""
    if not isinstance(model.ship, HullModelShip):
        raise ShiprollInputError(f"{_where(key, source)}: the {model.kind} model has no hull length; give {froude_key}")
    length = model.ship.ship.loading.offsets.length
    speed = number(speed_kn, key, source, ge=0) * KNOT
    ship_speed(speed, key, source, "kn")
    froude = speed / math.sqrt(GRAVITY * length)
    if froude >= 1:  # as froude_number: the model is a displacement ship's
        raise ShiprollInputError(f"{_where(key, source)}: {speed_kn:g} kn is Fn = {froude:.3g} on the hull's "
                                 f"{length:.4g} m; expected Fn < 1")
    return froude


def with_speed_kn(model: ModelFile, speed_kn, source: str) -> ModelFile:
    """A speed in knots is kept as the Froude number of the hull's length (the map's axes are in Fn)."""
    from dataclasses import replace

    froude = froude_of_speed_kn(model, speed_kn, source)
    return replace(model, encounter=replace(model.encounter, froude_number=froude))
