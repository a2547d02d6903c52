"""CLI: the IMO second-generation intact stability checks (MSC.1/Circ.1627): parametric roll, Levels 1 and 2."""

import math
from pathlib import Path

import click

from shiproll.descriptions.constants import KNOT, SEA_WATER_DENSITY
from shiproll.errors import ShiprollInputError
from shiproll.interfaces.cli._common import (FLOAT, INPUT_FILE, _emit_dataset, _finite, _positive, _progress_factory, _write_out, cli,
                                             json_option, out_option, outputs_ready, preset_option_for)
from shiproll.interfaces.cli.hull import HULL_PRESET_KINDS, _hull_input, _loading_values

# what --json prints first (the rest of the Dataset follows)
SUMMARY = ("delta_gm1", "gm", "ratio", "r_pr", "method", "verdict", "vulnerable", "length", "breadth", "draft", "depth",
           "full_load_draft", "d_h", "d_l", "reserve_ratio", "midship_coefficient", "bilge_keel_area", "gm_max", "gm_min")
SUMMARY_LEVEL2 = ("c1", "c1_upper", "c2", "c2_upper", "r_pr1", "r_pr2", "verdict", "vulnerable", "kg", "gm", "r_pr", "roll_period", "service_speed",
                  "roll_damping_linear", "roll_damping_quadratic", "roll_damping_cubic")


@cli.group()
def sgisc():
    """IMO second-generation intact stability criteria (MSC.1/Circ.1627): vulnerability checks."""


def _offsets_and_loading(file, preset):
    """A hull with its loading from a [hull] TOML file, a study file whose [ship] names its hull, an
    offsets CSV or a preset."""
    if file is not None and Path(file).suffix.lower() == ".toml":
        from shiproll.descriptions.files import HullShip, load_study, read_toml

        if "hull" not in read_toml(file):
            ship = load_study(file).ship
            if not isinstance(ship, HullShip):
                raise ShiprollInputError(f"{file}: expected a [hull] section or a [ship] that names its hull")
            return ship.loading.offsets, ship.loading
    return _hull_input(file, preset)


def _kg_axis(against_kg, plot):
    """The KGs of --against-kg (None without it), then the output paths (--out, and --plot, which needs
    the sweep): the last of the command's checks before its study."""
    from shiproll.descriptions.coupled import parse_axis
    from shiproll.interfaces.output import check_out_path

    if against_kg is None:
        if plot is not None:
            raise ShiprollInputError("--plot: the figure is the verdict against KG; give --against-kg LO:HI:N")
        outputs_ready()
        return None
    axis = parse_axis(against_kg, "--against-kg", "command line", gt=0)
    if axis.n < 2:
        raise ShiprollInputError(f"--against-kg: expected N >= 2 heights of G, received {axis.n}")
    outputs_ready()  # the inputs are checked: now where the results go
    if plot is not None:
        check_out_path(plot, "--plot", (".png",))
    return axis.values


@sgisc.command("parametric-roll")
@click.argument("file", required=False, type=INPUT_FILE)
@preset_option_for(*HULL_PRESET_KINDS, what="instead of FILE (trawler, trawler-tank and trawler-hull bring the default "
                                            "ship's hull with its loading)")
@click.option("--level", type=int, default=1, show_default=True,
              help="Vulnerability level: 1 (dGM1 / GM against R_PR) or 2 (C1 and C2; needs a ship whose [ship] "
                   "names its hull, for its roll inertia, and --service-speed-kn).")
@click.option("--draft", type=FLOAT, help="Draft [m] (or give --displacement; default: the file's loading).")
@click.option("--displacement", type=FLOAT, help="Mass displacement [kg] (or give --draft).")
@click.option("--kg", type=FLOAT, help="Height of G above the baseline [m] (default: the file's).")
@click.option("--density", type=FLOAT, default=SEA_WATER_DENSITY, show_default=True, help="Water density [kg/m^3].")
@click.option("--bilge-keel-area", type=FLOAT, help="Total overall area A_k of the bilge keels, both sides [m^2] "
                                                  "(Level 1; default 2 l_BK b_BK, or 0).")
@click.option("--bilge-keel-length", type=FLOAT, default=0.0, show_default=True, help="Length l_BK of each bilge keel [m].")
@click.option("--bilge-keel-breadth", type=FLOAT, default=0.0, show_default=True, help="Breadth b_BK of each bilge keel [m].")
@click.option("--service-speed-kn", type=FLOAT, help="Service speed V_S [kn] (Level 2).")
@click.option("--roll-damping-ratio", type=FLOAT,
              help="Linear roll damping ratio for Level 2's roll (default: the simplified Ikeda estimate from the hull).")
@click.option("--constants", "constants_file", type=INPUT_FILE,
              help="The data file of the criteria's constants (default: shiproll/data/sgisc_parametric_roll.toml; "
                   "export and correct it to use other values).")
@click.option("--scatter", "scatter_file", type=INPUT_FILE,
              help="Level 2: a wave scatter table (CSV: a first row of a label and the T_z of the columns [s], then "
                   "rows of H_s [m] and counts, e.g. IACS Rec. 34's North Atlantic table) whose cells weight C2's sea "
                   "states, instead of the constants file's sea states.")
@click.option("--sharp-bilge", is_flag=True, help="The ship has a sharp bilge (R_PR takes its fixed value).")
@click.option("--midship-coefficient", type=FLOAT, help="C_m at the draft (default: from the offsets amidships).")
@click.option("--full-load-draft", type=FLOAT, help="Draft at full load d_full [m] (default: the loading's draft).")
@click.option("--route", type=click.Choice(("auto", "simplified", "alternative")), default="auto", show_default=True,
              help="dGM1 from the waterplane inertias (simplified) or GM on the wave (alternative); auto: the criteria's rule.")
@click.option("--against-kg", "against_kg", metavar="LO:HI:N",
              help="Also the verdict over KG from LO to HI [m] (N values) on both routes, and the KG at which the "
                   "loading becomes vulnerable (with --plot a figure, with --out .nc the Dataset of the sweep).")
@click.option("--plot", type=click.Path(path_type=Path), help="PNG of the verdict against KG (needs --against-kg).")
@json_option
@out_option((".nc",), "the check's Dataset")
def parametric_roll(file, preset, level, draft, displacement, kg, density, bilge_keel_area, bilge_keel_length,
                    bilge_keel_breadth, service_speed_kn, roll_damping_ratio, constants_file, scatter_file, sharp_bilge,
                    midship_coefficient, full_load_draft, route, against_kg, plot, as_json, out):
    """Parametric-roll vulnerability of a hull loading, Levels 1 and 2 of MSC.1/Circ.1627.

    dGM1 is the amplitude of the GM variation on a wave as long as the ship and S_W L high: from the
    waterplane inertias at the drafts d_H and d_L (simplified route), or, where the hull's reserve
    volume above the waterline rules that out, half the range of GM on the wave with sinkage and trim
    balanced at crest positions every 0.1 L (alternative route). The loading is vulnerable when
    dGM1 / GM exceeds R_PR (from the midship coefficient and the bilge-keel area). The constants and
    their sources are in shiproll/data/sgisc_parametric_roll.toml and are printed with the result.

    Level 2: C1 weighs the wave cases of the criteria in which GM on the wave (sinkage and trim
    balanced) fails both its variation limit and the speed condition; C2 weighs the sea states in
    which the 1-DOF roll in Grim's effective wave (length L) exceeds 25 deg, averaged over head and
    following seas at the criteria's speeds and zero speed. Roll damping from the simplified Ikeda
    method unless --roll-damping-ratio is given. Not vulnerable when C1 <= R_PR1 or C2 <= R_PR2.

    FILE is a [hull] TOML file, a study file whose [ship] names its hull, or an offsets CSV (then give
    --draft or --displacement and --kg); Level 2 needs the study file (or --preset trawler).
    """
    from shiproll.descriptions.sgisc import load_parametric_roll_constants
    from shiproll.studies.sgisc import parametric_roll_level1

    if level not in (1, 2):
        raise ShiprollInputError(f"--level: expected 1 or 2, received {level}")
    for flag, value in (("--bilge-keel-length", bilge_keel_length), ("--bilge-keel-breadth", bilge_keel_breadth)):
        if not (math.isfinite(value) and value >= 0):
            raise ShiprollInputError(f"{flag}: expected a length >= 0 m, received {value!r}")
    if level == 2:  # Level 1's own inputs would be ignored at Level 2 without a word
        level1_only = {"--bilge-keel-area": bilge_keel_area, "--midship-coefficient": midship_coefficient,
                       "--full-load-draft": full_load_draft, "--route": None if route == "auto" else route,
                       "--density": None if density == SEA_WATER_DENSITY else density}
        for flag, value in level1_only.items():
            if value is not None:
                raise ShiprollInputError(f"{flag}: a Level 1 input; Level 2 takes the bilge keels as --bilge-keel-length "
                                         f"and --bilge-keel-breadth and the water from the study file, received {flag} "
                                         f"{value}")
    if bilge_keel_area is None:
        bilge_keel_area = 2.0 * bilge_keel_length * bilge_keel_breadth
    constants = load_parametric_roll_constants(constants_file)
    if level == 2:
        return _level2(file, preset, draft, displacement, kg, bilge_keel_length, bilge_keel_breadth, service_speed_kn,
                       roll_damping_ratio, constants_file, scatter_file, sharp_bilge, against_kg, plot, as_json, out,
                       constants)
    for flag, value in (("--service-speed-kn", service_speed_kn), ("--roll-damping-ratio", roll_damping_ratio),
                        ("--scatter", scatter_file)):
        if value is not None:
            raise ShiprollInputError(f"{flag}: a Level 2 input; expected --level 2, received --level {level}")
    offsets, loading = _offsets_and_loading(file, preset)
    if not hasattr(offsets, "sections"):
        raise ShiprollInputError("sgisc parametric-roll needs offsets (CSV, [hull] TOML or preset), not a mesh")
    draft, displacement, kg = _loading_values(offsets, loading, file or preset, draft, displacement, kg, density, False)
    if midship_coefficient is not None:
        _finite(midship_coefficient, "--midship-coefficient")
    _finite(kg, "--kg"), _positive(density, "--density"), _finite(bilge_keel_area, "--bilge-keel-area")
    kgs = _kg_axis(against_kg, plot)
    with _progress_factory()("GM along the wave") as progress:
        ds = parametric_roll_level1(offsets, kg, draft, displacement, density, bilge_keel_area, sharp_bilge,
                                    midship_coefficient, full_load_draft, route, constants, progress=progress)
    extra = {"out": str(out) if out else None}
    if kgs is None:
        _write_out(ds, out)
    else:
        from shiproll.interfaces import figures
        from shiproll.studies.sgisc import level1_against_kg

        sweep = level1_against_kg(offsets, kgs, draft, displacement, _positive(density, "--density"),
                                  bilge_keel_area, sharp_bilge, midship_coefficient, full_load_draft, constants)
        _write_out(sweep, out)
        if plot is not None:
            figures.sgisc_level1_against_kg(sweep, plot, kg)
        extra.update({k: sweep.attrs[k] for k in ("critical_kg_simplified", "critical_kg_alternative",
                                                  "undetermined_kgs_simplified", "undetermined_kgs_alternative")},
                     plot=str(plot) if plot else None)
    rest = [k for k in ds.data_vars if k not in SUMMARY]
    _emit_dataset(ds, as_json, [*SUMMARY, *rest], extra=extra)


def _level2(file, preset, draft, displacement, kg, bilge_keel_length, bilge_keel_breadth, service_speed_kn,
            roll_damping_ratio, constants_file, scatter_file, sharp_bilge, against_kg, plot, as_json, out, constants):
    """``--level 2``: the ship (hull, loading and roll inertia) from a study file or preset."""
    from dataclasses import replace

    from shiproll.descriptions._checks import ship_speed
    from shiproll.descriptions.files import HullShip, load_study, read_toml
    from shiproll.descriptions.hull import check_loading
    from shiproll.descriptions.presets import preset_path
    from shiproll.descriptions.sgisc import load_parametric_roll_level2_constants, load_wave_scatter, with_wave_scatter
    from shiproll.studies.sgisc_level2 import level2_tables, level2_verdict

    if service_speed_kn is None:
        raise ShiprollInputError("--service-speed-kn: Level 2 needs the service speed V_S [kn]")
    service_speed = _positive(service_speed_kn, "--service-speed-kn") * KNOT
    ship_speed(service_speed, "--service-speed-kn", unit="kn")
    if roll_damping_ratio is not None and not (math.isfinite(roll_damping_ratio) and 0 < roll_damping_ratio < 1):
        raise ShiprollInputError(f"--roll-damping-ratio: expected 0 < zeta < 1, received {roll_damping_ratio!r}")
    if (file is None) == (preset is None):
        raise ShiprollInputError(f"give exactly one of FILE or --preset, received {'both' if file else 'neither'}")
    source = file if file is not None else preset_path(preset)
    is_study = Path(source).suffix.lower() == ".toml" and "hull" not in read_toml(source)
    ship = load_study(source).ship if is_study else None
    if not isinstance(ship, HullShip):
        raise ShiprollInputError(f"{file or preset}: Level 2 needs the roll inertia: expected a study file (or preset) "
                                 "whose [ship] names its hull")
    loading = ship.loading
    check_loading(loading.offsets, None if kg is None else _finite(kg, "--kg"),
                  None if displacement is None else _positive(displacement, "--displacement"), loading.density,
                  kg_name="--kg", displacement_name="--displacement")
    if draft is not None or displacement is not None:
        loading = replace(loading, draft=draft, displacement=displacement)
    if kg is not None:
        loading = replace(loading, kg=_finite(kg, "--kg"))
    ship = replace(ship, loading=loading)
    level2_constants = load_parametric_roll_level2_constants(constants_file)
    if scatter_file is not None:
        level2_constants = with_wave_scatter(level2_constants, load_wave_scatter(scatter_file))
    kgs = _kg_axis(against_kg, plot)
    with _progress_factory()("GM and GZ on the waves") as progress:
        tables = level2_tables(ship, level2_constants, progress)
    options = dict(bilge_keel_length=bilge_keel_length, bilge_keel_breadth=bilge_keel_breadth, sharp_bilge=sharp_bilge,
                   damping_ratio=roll_damping_ratio, constants=level2_constants)
    ds = level2_verdict(ship, tables, service_speed, level1_constants=constants, **options)
    extra = {"out": str(out) if out else None}
    if kgs is None:
        _write_out(ds, out)
    else:
        from shiproll.interfaces import figures
        from shiproll.studies.sgisc import level1_against_kg
        from shiproll.studies.sgisc_level2 import level2_against_kg

        sweep = level2_against_kg(ship, kgs, service_speed, tables=tables, **options)
        _write_out(sweep, out)
        if plot is not None:
            first = level1_against_kg(loading.offsets, kgs, loading.draft, loading.displacement, loading.density,
                                      2.0 * bilge_keel_length * bilge_keel_breadth, sharp_bilge, constants=constants)
            figures.sgisc_level1_against_kg(first, plot, loading.kg, level2=sweep)
        extra.update(critical_kg_level2=sweep.attrs["critical_kg"], critical_kg_level2_note=sweep.attrs["critical_kg_note"],
                     undetermined_kgs_level2=sweep.attrs["undetermined_kgs"], plot=str(plot) if plot else None)
    rest = [k for k in ds.data_vars if k not in SUMMARY_LEVEL2]
    _emit_dataset(ds, as_json, [*SUMMARY_LEVEL2, *rest], extra=extra)
