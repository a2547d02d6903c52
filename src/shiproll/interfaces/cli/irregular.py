"""CLI: parametric roll in irregular seas: the probability of large roll within an exposure, from many
random-phase realizations through the coupled heave-roll-pitch(-tank) model (shiproll.studies.irregular),
for one sea state and speed (``irregular``) or over a grid of sea states and speeds (``irregular-map``)."""

import math
import warnings
from contextlib import contextmanager

import click

from shiproll.descriptions.seas import SPECTRUM_NAMES
from shiproll.errors import ShiprollInputError, ShiprollWarning, warn
from shiproll.interfaces.cli._common import FLOAT, INPUT_FILE, _emit, _progress_factory, cli, json_option, out_option, \
    outputs_ready
from shiproll.interfaces.cli.coupled import _design_options, _model, _number, _plot_option, _pump_flags, _resolved, \
    _run_settings, _with, _write, config_argument, model_preset_option

WITH_TANK, WITHOUT_TANK = "with tank", "without tank"
# the most work one command takes on (a slip of a few zeros would ask for hours or the machine's memory)
MAX_REALIZATIONS = 10_000  # per sea state and speed
MAX_COMPONENTS = 20_000  # per realization
MAX_RECORD = 6 * 3600.0  # [s] the record and the ramp, each
MAX_CONDITIONS = 1000  # a map's sea states times speeds
# the library's names of what a flag sets, for its errors and warnings ("peak_period: ..." -> "--tp: ...")
FLAGS = {"significant_height": "--hs", "peak_period": "--tp", "zero_crossing_period": "--tz", "mean_period": "--t1",
         "peak_enhancement": "--gamma", "duration": "--duration", "ramp": "--ramp", "realizations": "--realizations",
         "components": "--components", "exposure": "--exposure-h", "thresholds": "--thresholds-deg",
         "lost_energy": "--lost-energy", "seed": "--seed",
         "periods": "--duration, --ramp (in periods of the fastest wave component met)"}


def _flags_named(message: str) -> str:
    """``message`` with its leading library name (``peak_period: ...``, or after the sea state's default
    source, ``sea state: peak_period: ...``) replaced by the flag that set it."""
    parts = message.split(": ", 2)
    for k in range(min(2, len(parts) - 1)):
        if parts[k] in FLAGS:
            return ": ".join([FLAGS[parts[k]], *parts[k + 1:]])
    return message


@contextmanager
def _said_as_flags(grid_cells: bool = False):
    """Input errors and warnings of the library raised inside, said with the flags' names; with
    ``grid_cells`` (a map's many sea states and speeds) a warning of one kind (its leading name) once, with
    how many more there were, instead of once per cell. It yields a dict: ``quiet`` set true drops the
    warnings (those of a sea state that is not run)."""
    state = {"quiet": False}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ShiprollWarning)
        try:
            yield state
        except ShiprollInputError as exc:
            raise ShiprollInputError(_flags_named(str(exc))) from None
    if state["quiet"]:
        return
    kinds = {}
    for w in caught:
        if not issubclass(w.category, ShiprollWarning):
            warnings.warn(w.message, w.category)
            continue
        text = _flags_named(str(w.message))
        kinds.setdefault(text.partition(":")[0] if grid_cells else text, []).append(text)
    for texts in kinds.values():
        more = f" (and {len(texts) - 1} more sea state(s) or speed(s) like it)" if grid_cells and len(texts) > 1 else ""
        warn(texts[0] + more)


def _count(value, flag, low, high=None):
    if value is not None and (value < low or (high is not None and value > high)):
        expected = f">= {low}" if high is None else f"from {low} to {high}"
        raise ShiprollInputError(f"{flag}: expected a whole number {expected}, received {value!r}")
    return value


def _thresholds(text: str) -> tuple:
    """'25,30,40' [deg] -> distinct roll angles [rad], in the order given."""
    try:
        values = [float(part) for part in text.split(",")]
    except ValueError:
        raise ShiprollInputError(f"--thresholds-deg: expected roll angles [deg] separated by commas, e.g. 25,30,40, "
                                 f"received {text!r}") from None
    if not all(math.isfinite(v) and 0 < v < 180 for v in values):
        raise ShiprollInputError(f"--thresholds-deg: expected angles between 0 and 180 deg, received {text!r}")
    if len(set(values)) != len(values):
        raise ShiprollInputError(f"--thresholds-deg: expected distinct angles, received {text!r}")
    return tuple(math.radians(v) for v in values)


def _settings(realizations, duration, ramp, components, lost_energy, random_amplitudes, seed, thresholds_deg,
              exposure_h):
    """The study's IrregularSettings from the flags (times in s, the exposure given in hours)."""
    from shiproll.studies.irregular import IrregularSettings

    _count(realizations, "--realizations", 1, MAX_REALIZATIONS)
    _count(components, "--components", 1, MAX_COMPONENTS)
    _count(seed, "--seed", 0)
    for flag, value in (("--duration", duration), ("--ramp", ramp), ("--exposure-h", exposure_h)):
        _number(value, flag, gt=0)
    for flag, value in (("--duration", duration), ("--ramp", ramp)):
        if value > MAX_RECORD:
            raise ShiprollInputError(f"{flag}: expected at most {MAX_RECORD:g} s ({MAX_RECORD / 3600:g} h; the exposure "
                                     f"is --exposure-h), received {value:g} s")
    if lost_energy is not None and not (math.isfinite(lost_energy) and 0 < lost_energy < 1):
        raise ShiprollInputError(f"--lost-energy: expected a share of the spectrum's energy between 0 and 1, received "
                                 f"{lost_energy!r}")
    if exposure_h * 3600.0 < duration:
        raise ShiprollInputError(f"--exposure-h: expected at least the record's --duration {duration:g} s, received "
                                 f"{exposure_h:g} h = {exposure_h * 3600:g} s")
    given = {"lost_energy": lost_energy} if lost_energy is not None else {}
    with _said_as_flags():
        return IrregularSettings(duration=duration, ramp=ramp, realizations=realizations, seed=seed,
                                 components=components, random_amplitudes=random_amplitudes,
                                 thresholds=_thresholds(thresholds_deg), exposure=exposure_h * 3600.0, **given)


def _spectrum(name):
    return SPECTRUM_NAMES[name]


def _sea_state(spectrum, significant_height, peak_period=None, zero_crossing_period=None, mean_period=None,
               gamma=None, refuse_breaking=True):
    """The SeaState of the flags, each period only with the spectrum that takes it, and whether it is beyond
    the breaking limit: refused (``refuse_breaking``) or said, without its warnings (it is not run)."""
    from shiproll.descriptions.seas import SeaState

    periods = {"--tp": peak_period, "--tz": zero_crossing_period, "--t1": mean_period}
    takes = ("--tz", "--t1") if spectrum == "ittc" else ("--tp",)
    given = [flag for flag, value in periods.items() if value is not None]
    if len(given) != 1 or given[0] not in takes:
        raise ShiprollInputError(f"--spectrum {spectrum}: expected exactly one of {', '.join(takes)} [s], received "
                                 f"{', '.join(given) or 'none'}")
    if gamma is not None and spectrum != "jonswap":
        raise ShiprollInputError(f"--gamma: expected only with --spectrum jonswap, received --spectrum {spectrum}")
    if significant_height is None:
        raise ShiprollInputError(f"--hs: expected the significant wave height [m] of the {spectrum} spectrum, "
                                 "received none")
    with _said_as_flags() as state:
        sea = SeaState(spectrum, significant_height=significant_height, peak_period=peak_period,
                       zero_crossing_period=zero_crossing_period, mean_period=mean_period, peak_enhancement=gamma)
        state["quiet"] = breaking = _breaking(sea, "--hs, --tp" if peak_period else "--hs, --tz/--t1", refuse_breaking)
    return sea, breaking


def _breaking(sea, flags, refuse=True) -> bool:
    """Whether ``sea`` is steeper than the breaking limit (DNV-RP-C205 section 3.5.5.4); with ``refuse``
    an input error naming ``flags`` instead."""
    steepness, limit = _steepness(sea)
    if steepness > limit and refuse:
        raise ShiprollInputError(_breaking_text(sea, flags) + ": such seas break; give a lower H_s or a longer period")
    return steepness > limit


def _steepness(sea) -> tuple[float, float]:
    """(S_p, the breaking limit at the sea's T_p) (DNV-RP-C205 section 3.5.5.4)."""
    from shiproll.models.irregular_waves import steepness_and_limit

    return steepness_and_limit(sea)


def _breaking_text(sea, flags) -> str:
    steepness, limit = _steepness(sea)
    return (f"{flags}: the sea's steepness H_s / lambda_p = {steepness:.3g} is beyond {limit:.3g}, the breaking limit "
            f"of DNV-RP-C205 (section 3.5.5.4: 1/15 up to T_p = 8 s, 1/25 from 15 s)")


def _hull_model(model, room):
    """The model file checked for what irregular seas need: a hull kind with the exact restoring."""
    from shiproll.descriptions.coupled import HULL_KINDS

    if model.kind not in HULL_KINDS or model.restoring != "exact":
        raise ShiprollInputError(f"{model.path}: irregular seas need a hull model ({', '.join(HULL_KINDS)}) with the "
                                 f"exact restoring (the wave along the hull), received the {model.kind} model with the "
                                 f"{model.restoring} restoring")
    return model, room


def _has_tank(model) -> bool:
    from shiproll.studies.coupled_design import tank_design

    return tank_design(model)["tank"] != "none"


def _models(model, compare_bare: bool) -> dict:
    """{label: model file}: the model as given and, with ``compare_bare``, the same ship without its tank."""
    from shiproll.studies.coupled_design import without_tank

    if not _has_tank(model):
        return {WITHOUT_TANK: model}
    return {WITH_TANK: model, WITHOUT_TANK: without_tank(model)} if compare_bare else {WITH_TANK: model}


def _run(models: dict, seas, froude_numbers, model, settings, grid_cells=False):
    """The study on the resolved models, with progress on stderr and the library's warnings in flags."""
    from shiproll.studies.irregular import irregular_study

    outputs_ready()
    resolved = {name: _resolved(m) for name, m in models.items()}
    with _progress_factory()("irregular seas: realizations") as progress, _said_as_flags(grid_cells):
        ds = irregular_study(resolved, seas, froude_numbers, model.encounter.heading, settings, run=model.run,
                             progress=progress)
    first = next(iter(resolved.values()))
    ds.attrs["ship"] = first.name
    ds.attrs["ship_length"] = first.length
    return ds


def _speed_kn(ds) -> list:
    """The Froude numbers of a result in knots on its ship (U = Fn sqrt(g L))."""
    from shiproll.descriptions.constants import GRAVITY, KNOT

    return [float(fn) * math.sqrt(GRAVITY * ds.attrs["ship_length"]) / KNOT for fn in ds["froude_number"].values]


class _DEFAULTS:
    """The study's defaults (``shiproll.studies.irregular.IrregularSettings``), shown in the help; written here so
    that the CLI imports no compiled code before a command runs (tests/test_cli_irregular.py holds them equal)."""

    realizations, duration, ramp, lost_energy = 20, 600.0, 30.0, 0.01


def _common_options(f):
    options = (
        click.option("--heading-deg", type=FLOAT, metavar="D",
                     help="180 head seas, 0 following seas [deg] (long-crested; no other heading); default the file's "
                          "[waves]."),
        click.option("--realizations", type=int, default=_DEFAULTS.realizations, show_default=True, metavar="N",
                     help="Random-phase realizations per sea state and speed (the trials of the probabilities)."),
        click.option("--duration", type=FLOAT, default=_DEFAULTS.duration, show_default=True, metavar="S",
                     help="Recorded time of each realization [s], after the ramp."),
        click.option("--ramp", type=FLOAT, default=_DEFAULTS.ramp, show_default=True, metavar="S",
                     help="Time over which the wave is ramped in before the record starts [s]."),
        click.option("--components", type=int, metavar="N",
                     help="Wave components per realization; default the fewest whose spacing, as the ship meets them, "
                          "a record of --duration resolves (so the record does not repeat)."),
        click.option("--lost-energy", type=FLOAT, metavar="X",
                     help="Share of the spectrum's energy left outside the realization's band, half below and half "
                          f"above [-] (default {_DEFAULTS.lost_energy:g}: the shortest waves, which the hull filters, "
                          "out of the band; docs/theory.md 14.8)."),
        click.option("--random-amplitudes", is_flag=True,
                     help="Rayleigh-distributed component amplitudes as well as random phases (default: phases only, "
                          "each component's amplitude from the spectrum)."),
        click.option("--seed", type=int, default=0, show_default=True, metavar="K",
                     help="Seed of the random phases: the same seed gives the same realizations, bit for bit."),
        click.option("--thresholds-deg", default="25,30,40", show_default=True, metavar="A,B,...",
                     help="Roll angles [deg] whose exceedance is counted."),
        click.option("--exposure-h", type=FLOAT, default=3.0, show_default=True, metavar="H",
                     help="Exposure time [h]: the probabilities are of exceeding within it, from records of --duration "
                          "taken as independent stretches of the sea (P = 1 - (1 - p)^(T / t))."),
        click.option("--initial-heel-deg", type=FLOAT, metavar="D",
                     help="Roll disturbance at the start of each record [deg] (long-crested head or following seas "
                          "give no roll moment: roll grows from it only parametrically); default [simulation]."),
        click.option("--capsize-angle-deg", type=FLOAT, metavar="D",
                     help="|roll| that ends a realization as a capsize [deg]; default the angle of vanishing "
                          "stability."),
    )
    return _with(options)(f)


def _sea_flags(periods_help):
    return _with((
        click.option("--spectrum", type=click.Choice(list(SPECTRUM_NAMES)), default="jonswap", show_default=True,
                     help="jonswap (H_s, T_p, gamma), ittc (two-parameter Bretschneider: H_s and T_z or T_1), pm "
                          "(Pierson-Moskowitz: H_s, T_p)."),
        *periods_help,
        click.option("--gamma", type=FLOAT, metavar="G", help="JONSWAP peak enhancement gamma [-] (default 3.3)."),
    ))


def _prepare(config, preset, tank, tank_tuning, tank_mass_ratio, tank_damping, heading_deg, initial_heel_deg,
             capsize_angle_deg, controller=None, pump=None):
    model, room = _hull_model(*_model(config, preset, tank, tank_tuning, tank_mass_ratio, tank_damping,
                                      heading_deg=heading_deg, controller=controller, pump=pump))
    return _run_settings(model, initial_heel_deg, None, capsize_angle_deg), room


def _header(model, ds) -> dict:
    """What every summary says of the run: model, heading, realizations, record and exposure."""
    import json

    settings = json.loads(ds.attrs["solver_settings"])
    return {"model": model.kind, "ship": ds.attrs["ship"], "heading_deg": math.degrees(model.encounter.heading),
            "realizations": settings["realizations"], "duration": settings["record"], "ramp": settings["ramp"],
            "components": settings["components"], "seed": settings["seed"],
            "random_amplitudes": settings["random_amplitudes"], "exposure_h": settings["exposure"] / 3600.0,
            "confidence": settings["confidence"], "interval": settings["interval"],
            "exposure_rule": ds.attrs["exposure_rule"]}


@cli.command("irregular")
@config_argument
@model_preset_option
@_design_options
@_sea_flags((
    click.option("--spectrum-file", type=INPUT_FILE, metavar="FILE.csv",
                 help="A spectrum table instead of --spectrum, --hs and the periods: CSV of omega [rad/s], "
                      "S [m^2 s/rad] (one-sided), a header row, linear between rows."),
    click.option("--hs", type=FLOAT, metavar="H", help="Significant wave height H_s = 4 sqrt(m0) [m]."),
    click.option("--tp", type=FLOAT, metavar="T", help="Peak period T_p [s] (jonswap, pm)."),
    click.option("--tz", type=FLOAT, metavar="T", help="Zero-crossing period T_z [s] (ittc)."),
    click.option("--t1", type=FLOAT, metavar="T", help="Mean period T_1 = 2 pi m0 / m1 [s] (ittc, instead of --tz)."),
))
@click.option("--froude-number", type=FLOAT, help="Froude number U / sqrt(g L) [-]; default the file's [waves].")
@click.option("--speed-kn", type=FLOAT, metavar="V", help="Ship speed [kn] (instead of --froude-number; L the hull's "
                                                          "length).")
@_common_options
@click.option("--compare-bare/--no-compare-bare", default=None,
              help="Also run the ship without its tank on the same realizations (the default when the model has a "
                   "tank).")
@out_option((".nc",), "every realization's outcomes and the probabilities")
@_plot_option("the distribution of the largest roll and the standard deviations")
@json_option
def irregular_command(config, preset, tank, tank_tuning, tank_mass_ratio, tank_damping, controller, pump_max_pressure,
                      pump_max_flow, pump_max_power, spectrum, spectrum_file, hs, tp, tz, t1, gamma, froude_number,
                      speed_kn, heading_deg, realizations, duration, ramp, components, lost_energy, random_amplitudes,
                      seed, thresholds_deg, exposure_h, initial_heel_deg, capsize_angle_deg, compare_bare, out, plot,
                      as_json):
    """The probability of large roll in a long-crested irregular sea: N random-phase realizations of
    the sea state through the coupled heave-roll-pitch(-tank) model (the hull's exact restoring with each
    component's wave along the hull, radiation by Cummins' equation), and from their records the
    probability that |roll| exceeds each threshold within the exposure, with its confidence interval
    (Clopper-Pearson, 95 %), the capsize probability, the distribution of the largest roll and the
    standard deviations of heave, roll, pitch and the tank.

    A model with a tank is run with it and, on the same realizations, without it (common random
    numbers: the tank's effect is measured on the same waves; --no-compare-bare runs the tank alone). A
    realization that fails numerically is counted apart, in no probability. A sea steeper than the
    breaking limit of DNV-RP-C205 (H_s / lambda_p over 1/15 up to T_p = 8 s, 1/25 from 15 s) is refused.
    """
    from shiproll.interfaces.summary import irregular_summary
    from shiproll.studies.coupled_design import tank_design

    model, room = _prepare(config, preset, tank, tank_tuning, tank_mass_ratio, tank_damping, heading_deg,
                           initial_heel_deg, capsize_angle_deg, controller,
                           _pump_flags(pump_max_pressure, pump_max_flow, pump_max_power))
    froude = _froude_number(model, froude_number, speed_kn)
    if spectrum_file is not None:
        given = [flag for flag, value in (("--hs", hs), ("--tp", tp), ("--tz", tz), ("--t1", t1), ("--gamma", gamma))
                 if value is not None]
        if given:
            raise ShiprollInputError(f"--spectrum-file: the table gives the sea state; give it without {', '.join(given)}")
        from shiproll.descriptions.seas import load_spectrum_table

        sea = load_spectrum_table(spectrum_file)
        _breaking(sea, "--spectrum-file")
    else:
        sea, _ = _sea_state(_spectrum(spectrum), hs, tp, tz, t1, gamma)
    settings = _settings(realizations, duration, ramp, components, lost_energy, random_amplitudes, seed, thresholds_deg,
                         exposure_h)
    if compare_bare and not _has_tank(model):
        raise ShiprollInputError("--compare-bare: the model has no tank to compare with (--tank none, or a model "
                                 "without one)")
    ds = _run(_models(model, compare_bare is not False), [sea], [froude], model, settings)
    ds.attrs.update(tank_design(model, room))
    _write(ds, out, plot, "irregular_roll_maxima")
    labels = ds["tank"].values.tolist()
    summary = {**_header(model, ds), "spectrum": sea.spectrum, "significant_height": float(ds["significant_height"][0]),
               "peak_period": float(ds["peak_period"][0]), "zero_crossing_period": float(ds["zero_crossing_period"][0]),
               "peak_enhancement": sea.peak_enhancement, "froude_number": froude, "speed_kn": _speed_kn(ds)[0],
               **irregular_summary(ds, labels[0]), "tank_label": labels[0]}
    summary.update(_pump_of(ds, labels[0]))
    if labels[0] == WITHOUT_TANK:
        del summary["tank_std_deg"]  # no tank
    if WITHOUT_TANK in labels[1:]:
        summary["without_tank"] = {k: v for k, v in irregular_summary(ds, WITHOUT_TANK).items() if k != "tank_std_deg"}
    summary.update(tank_design(model, room))
    summary.update(out=str(out) if out else None, plot=str(plot) if plot else None)
    _emit(summary, as_json, _irregular_lines(summary, labels))


def _pump_of(ds, label) -> dict:
    """The controller and the pump's numbers of the tank label ``label`` (``interfaces.summary.pump_summary``) where
    the study's Dataset has them (an active tank): the largest over its realizations (and a map's cells), the mean
    energy per hour and saturated share; ``label`` None: the controller alone."""
    from shiproll.interfaces.summary import pump_summary
    from shiproll.studies.pump import has_pump

    if label is None or not has_pump(ds):
        out = {k: v for k, v in pump_summary(ds).items() if k == "controller"}
        if "controller" not in out and "controller" in ds.coords:  # per tank: the tank's law (none: no tank)
            laws = sorted({str(law) for law in ds["controller"].values} - {"none"})
            out["controller"] = ", ".join(laws) if laws else "none"
        return out
    return pump_summary(ds.sel(tank=label), "realizations with a record")


def _froude_number(model, froude_number, speed_kn) -> float:
    """Fn from --froude-number or --speed-kn (at most one; default the file's [waves])."""
    from shiproll.descriptions.coupled import froude_of_speed_kn

    if froude_number is not None and speed_kn is not None:
        raise ShiprollInputError(f"give one of --froude-number and --speed-kn, received both (Fn {froude_number:g}, "
                                 f"{speed_kn:g} kn)")
    if speed_kn is not None:
        return froude_of_speed_kn(model, speed_kn, None, "--speed-kn", "--froude-number")
    if froude_number is None:
        return model.encounter.froude_number
    if not (math.isfinite(froude_number) and 0 <= froude_number < 1):
        raise ShiprollInputError(f"--froude-number: expected 0 <= Fn < 1, received {froude_number!r}")
    return froude_number


def _irregular_lines(summary: dict, labels) -> list[str]:
    def fmt(value, spec=".3g"):
        return "-" if value is None or (isinstance(value, float) and not math.isfinite(value)) else format(value, spec)

    period = (f"T_p {fmt(summary['peak_period'])} s" if math.isfinite(summary["peak_period"])
              else f"T_z {fmt(summary['zero_crossing_period'])} s")
    sea = ("spectrum table" if summary["spectrum"] == "table" else
           f"{summary['spectrum']} H_s {fmt(summary['significant_height'])} m, {period}")
    lines = [f"irregular seas: {summary['ship']}, {sea}, Fn {summary['froude_number']:.3g} ({summary['speed_kn']:.3g} kn), "
             f"heading {summary['heading_deg']:g} deg",
             f"{summary['realizations']} realizations of {summary['duration']:.4g} s ({summary['components']} components, "
             f"seed {summary['seed']}), exposure {summary['exposure_h']:g} h",
             f"{'':26s}" + "".join(f"{label:>34s}" for label in labels)]
    runs = [summary] + ([summary["without_tank"]] if "without_tank" in summary else [])
    for i, threshold in enumerate(summary["thresholds_deg"]):
        cells = [f"{fmt(r['exceedance_probability'][i])} [{fmt(r['ci_low'][i])}, {fmt(r['ci_high'][i])}]" for r in runs]
        lines.append(f"P(|roll| > {threshold:g} deg)".ljust(26) + "".join(f"{c:>34s}" for c in cells))
    rows = (("P(capsize)", lambda r: f"{fmt(r['capsize_probability'])} [{fmt(r['capsize_ci_low'])}, "
                                     f"{fmt(r['capsize_ci_high'])}]"),
            ("roll max [deg] q50/90/99", lambda r: " / ".join(fmt(v) for v in r["roll_max_deg"].values())),
            ("std heave [m]", lambda r: fmt(r["heave_std"])),
            ("std roll [deg]", lambda r: fmt(r["roll_std_deg"])),
            ("std pitch [deg]", lambda r: fmt(r["pitch_std_deg"])),
            ("H_s realized [m]", lambda r: fmt(r["hs_realized_mean"])),
            ("capsized/failed", lambda r: f"{r['capsized']} / {r['failed']}"))
    for name, cell in rows:
        lines.append(name.ljust(26) + "".join(f"{cell(r):>34s}" for r in runs))
    if "pump_over" in summary:
        lines.append(_pump_line(summary["controller"], summary))
    lines.append(summary["exposure_rule"])
    return lines


def _pump_line(law: str, pump: dict) -> str:
    """The pump's numbers of a ``pump_summary`` of many realizations as one line."""
    def fmt(value):
        return "-" if value is None else format(value, ".3g")

    return (f"pump ({law}): largest {fmt(pump['pump_pressure_max_kpa'])} kPa, {fmt(pump['pump_flow_max'])} m3/s, "
            f"{fmt(pump['pump_power_max_kw'])} kW; mean {fmt(pump['pump_energy_per_hour_mean_kwh'])} kW h per hour, "
            f"saturated {fmt(pump['pump_saturated_fraction_mean'])} of the steps ({pump['pump_over']})")


# --- the map --------------------------------------------------------------------------------------

def _axis_values(value, flag, **bounds):
    from shiproll.descriptions.coupled import parse_axis

    return parse_axis(value, flag, "command line", **bounds).values


def _froude_axis(model, froude_number, speed_kn):
    if (froude_number is None) == (speed_kn is None):
        raise ShiprollInputError(f"give one of --froude-number LO:HI:N and --speed-kn LO:HI:N, received "
                                 f"{'both' if froude_number else 'neither'}")
    if froude_number is not None:
        values = _axis_values(froude_number, "--froude-number", ge=0)
        if values[-1] >= 1:
            raise ShiprollInputError(f"command line: --froude-number: expected Fn < 1, received {froude_number!r}")
        return values
    from shiproll.descriptions.coupled import froude_of_speed_kn

    return [froude_of_speed_kn(model, v, None, "--speed-kn", "--froude-number")
            for v in _axis_values(speed_kn, "--speed-kn", ge=0)]


@cli.command("irregular-map")
@config_argument
@model_preset_option
@_design_options
@_sea_flags((
    click.option("--hs", required=True, metavar="LO:HI:N", help="Significant wave heights H_s [m]."),
    click.option("--tp", metavar="LO:HI:N", help="Peak periods T_p [s] (jonswap, pm)."),
    click.option("--tz", metavar="LO:HI:N", help="Zero-crossing periods T_z [s] (ittc)."),
))
@click.option("--froude-number", metavar="LO:HI:N", help="Froude numbers U / sqrt(g L) [-] (or --speed-kn).")
@click.option("--speed-kn", metavar="LO:HI:N", help="Ship speeds [kn] (or --froude-number; L the hull's length).")
@_common_options
@out_option((".nc",), "the map: every cell's probabilities and realizations")
@_plot_option("a heat map per speed of P(|roll| > the first threshold) with tank, without, and their difference")
@json_option
def irregular_map_command(config, preset, tank, tank_tuning, tank_mass_ratio, tank_damping, controller,
                          pump_max_pressure, pump_max_flow, pump_max_power, spectrum, hs, tp, tz, gamma, froude_number,
                          speed_kn, heading_deg, realizations, duration, ramp, components, lost_energy,
                          random_amplitudes, seed, thresholds_deg, exposure_h, initial_heel_deg, capsize_angle_deg, out,
                          plot, as_json):
    """The probability of large roll over a grid of sea states (H_s x T_p, or H_s x T_z for ittc) and
    speeds, with the tank and without it on the same realizations (a model without a tank: without
    only), as 'shiproll irregular' computes it for each cell. The NetCDF file holds the grid as
    dimensions (tank, significant_height, peak_period or zero_crossing_period, froude_number,
    realization, threshold), with speed_kn beside froude_number.

    Cells steeper than the breaking limit of DNV-RP-C205 (H_s / lambda_p over 1/15 up to T_p = 8 s,
    1/25 from 15 s) are not run: marked in the file (breaking = 1, their probabilities empty, status -1)
    and hatched in the figure; a grid with no cell below the limit is refused.
    """
    import numpy as np

    from shiproll.interfaces.summary import irregular_map_summary
    from shiproll.studies.coupled_design import tank_design
    from shiproll.studies.pump import has_pump

    model, room = _prepare(config, preset, tank, tank_tuning, tank_mass_ratio, tank_damping, heading_deg,
                           initial_heel_deg, capsize_angle_deg, controller,
                           _pump_flags(pump_max_pressure, pump_max_flow, pump_max_power))
    froude = _froude_axis(model, froude_number, speed_kn)
    name = _spectrum(spectrum)
    flag, period_name = ("--tz", "zero_crossing_period") if name == "ittc" else ("--tp", "peak_period")
    other = "--tp" if flag == "--tz" else "--tz"
    if (tp if flag == "--tz" else tz) is not None:
        raise ShiprollInputError(f"{other}: expected {flag} LO:HI:N for --spectrum {spectrum}, received {other}")
    if (tz if flag == "--tz" else tp) is None:
        raise ShiprollInputError(f"{flag}: expected LO:HI:N [s] for --spectrum {spectrum}, received none")
    heights = _axis_values(hs, "--hs", gt=0)
    periods = _axis_values(tz if flag == "--tz" else tp, flag, gt=0)
    if len(heights) * len(periods) * len(froude) > MAX_CONDITIONS:
        raise ShiprollInputError(f"--hs, {flag}, --froude-number/--speed-kn: expected at most {MAX_CONDITIONS} sea states "
                                 f"times speeds, received {len(heights)} x {len(periods)} x {len(froude)}")
    cells, seas, runnable = [], [], []
    with _said_as_flags(grid_cells=True):
        for h in heights:
            for t in periods:
                sea, breaking = _sea_state(name, float(h), gamma=gamma, refuse_breaking=False,
                                           **{period_name: float(t)})
                cells.append((float(h), float(t), *_steepness(sea)))
                seas.append(sea)
                if not breaking:
                    runnable.append(sea)
    if not runnable:
        raise ShiprollInputError(_breaking_text(seas[0], f"--hs, {flag}") + " in every cell of the grid (the least "
                                 "steep too): give lower H_s or longer periods")
    settings = _settings(realizations, duration, ramp, components, lost_energy, random_amplitudes, seed, thresholds_deg,
                         exposure_h)
    ds = _run(_models(model, True), runnable, froude, model, settings, grid_cells=True)
    ds = _on_grid(ds, heights, periods, period_name, cells)
    ds = ds.assign_coords(speed_kn=("froude_number", _speed_kn(ds), {"units": "kn", "long_name": "ship speed"}))
    ds.attrs.update(tank_design(model, room))
    _write(ds, out, plot, "irregular_map")
    breaking = int(ds["breaking"].values.sum())
    summary = {**_header(model, ds), "spectrum": name, "peak_enhancement": seas[0].peak_enhancement,
               "thresholds_deg": ds["threshold"].values.tolist(), "speed_kn": ds["speed_kn"].values.tolist(),
               "cells": len(cells), "breaking_cells": breaking,
               "steepness_limit": "DNV-RP-C205 section 3.5.5.4: H_s / lambda_p <= 1/15 up to T_p = 8 s, 1/25 from 15 s",
               **irregular_map_summary(ds), **tank_design(model, room),
               **_pump_of(ds, None),
               **({"pump": {label: _pump_of(ds, label) for label in ds["tank"].values.tolist()}} if has_pump(ds) else {}),
               "out": str(out) if out else None, "plot": str(plot) if plot else None}
    _emit(summary, as_json, _map_lines(summary, period_name, np))


def _on_grid(ds, heights, periods, period_name, cells):
    """The study's sea dimension unstacked onto (significant_height, period): cells not run (beyond the
    breaking limit) are empty (status -1, no trials), with every cell's steepness and the breaking mark."""
    import numpy as np

    dropped = [name for name in ("spectrum", "peak_period", "zero_crossing_period") if name != period_name]
    spectrum = str(ds["spectrum"].values[0])
    empty = {"status": -1, "trials": 0, "failed": 0}  # a cell not run; its other variables NaN
    grid = ds.drop_vars(dropped).set_index(sea=["significant_height", period_name]).unstack("sea", fill_value=empty)
    grid = grid.reindex({"significant_height": heights, period_name: periods}, fill_value=empty)
    grid["status"].attrs.update(flag_values="-1 0 1 2", flag_meanings="not_run_breaking completed capsized failed")
    shape = (len(heights), len(periods))
    steepness = np.array([c[2] for c in cells]).reshape(shape)
    limit = np.array([c[3] for c in cells]).reshape(shape)
    dims = ("significant_height", period_name)
    grid["steepness"] = (dims, steepness, {"long_name": "sea steepness H_s / lambda_p (lambda_p of the peak frequency)"})
    grid["steepness_limit"] = (dims, limit, {"long_name": "breaking limit of the steepness (DNV-RP-C205 3.5.5.4)"})
    grid["breaking"] = (dims, (steepness > limit).astype(np.int8),
                        {"long_name": "1: beyond the breaking limit, not run", "flag_values": "0 1"})
    grid["significant_height"].attrs.update(units="m", long_name="significant wave height")
    grid[period_name].attrs.update(units="s", long_name="peak period" if period_name == "peak_period"
                                   else "zero-crossing period")
    grid.attrs["spectrum"] = spectrum
    return grid.transpose("tank", "significant_height", period_name, "froude_number", ...)


def _map_lines(summary: dict, period_name: str, np) -> list[str]:
    symbol = "T_p" if period_name == "peak_period" else "T_z"
    periods = summary[period_name]
    lines = [f"irregular-seas map: {summary['ship']}, {summary['spectrum']}, heading {summary['heading_deg']:g} deg, "
             f"{summary['realizations']} realizations of {summary['duration']:.4g} s per cell, exposure "
             f"{summary['exposure_h']:g} h; {summary['breaking_cells']} of {summary['cells']} sea states beyond the "
             f"breaking limit (-)",
             f"P(|roll| > {summary['threshold_deg']:g} deg within the exposure), rows H_s [m], columns {symbol} [s]"]
    for k, (fn, kn) in enumerate(zip(summary["froude_number"], summary["speed_kn"])):
        for label, result in summary["results"].items():
            lines.append(f"Fn {fn:.3g} ({kn:.3g} kn), {label}:")
            lines.append(" " * 8 + "".join(f"{t:>8.3g}" for t in periods))
            for i, h in enumerate(summary["significant_height"]):
                row = np.asarray(result["exceedance_probability"], float)[i, :, k]
                lines.append(f"{h:8.3g}" + "".join(f"{v:8.3f}" if np.isfinite(v) else f"{'-':>8s}" for v in row))
    for label, pump in summary.get("pump", {}).items():
        if "pump_over" in pump and pump.get("controller") not in ("none", "passive"):  # a tank label with a pump
            lines.append(f"{label}: " + _pump_line(pump.get("controller", summary["controller"]), pump))
    lines.append(summary["exposure_rule"])
    return lines
