"""Shared pieces of the ``shiproll`` command line: the top group, argument checks, common
options, output helpers and the progress bar. No physics here."""

import math
import sys
from pathlib import Path

import click

from shiproll import __version__
from shiproll.descriptions.files import load_study
from shiproll.descriptions.presets import preset_path
from shiproll.errors import ShiprollInputError
from shiproll.interfaces.jsonout import to_json

FLOAT = click.FLOAT


def write_result(ds, path, figure_name=None):
    """Write by suffix; ``figure_name`` names the drawing in ``shiproll.interfaces.figures``."""
    outputs_ready()
    from shiproll.interfaces import figures
    from shiproll.interfaces.output import write_result as write

    return write(ds, path, getattr(figures, figure_name) if figure_name else None)


def _write_out(ds, out, figure_name=None):
    """Write the study's Dataset to ``--out`` (checked when parsed) if one was given."""
    if out is not None:
        write_result(ds, out, figure_name)


def _emit(summary: dict, as_json: bool, text_lines=None, units=None):
    """``--json``: the summary as JSON and nothing else; otherwise ``text_lines`` or a readable table
    (names, values to 4 significant figures, ``units`` where known)."""
    if as_json:
        click.echo(to_json(summary))
        return
    if text_lines is None:
        from shiproll.interfaces.text import text_lines as table

        text_lines = table(summary, units)
    for line in text_lines:
        click.echo(line)


def _emit_dataset(ds, as_json: bool, variables=None, attrs=None, extra=None):
    """:func:`_emit` of a study's Dataset: its summary (``shiproll.interfaces.summary``), with units."""
    from shiproll.interfaces.summary import dataset_summary, units_of

    summary = dataset_summary(ds, variables, attrs)
    if extra:
        summary.update(extra)
    _emit(summary, as_json, units=units_of(ds, variables))


def _study_file(file, preset, hull=None):
    """The study file (or preset) with its ship made plain: a ship that names its hull, or any ship
    with ``--hull``, takes displacement, GM, GZ and the GM variation from that hull."""
    from shiproll.studies.ship import resolve_study

    if (file is None) == (preset is None):
        raise ShiprollInputError(
            f"give exactly one of FILE or --preset, received {'both' if file else 'neither'}"
        )
    return resolve_study(load_study(file if file is not None else preset_path(preset), hull_file=hull))


def _positive(value, flag):
    if value is None:
        return None
    if not math.isfinite(value) or value <= 0:
        raise ShiprollInputError(f"{flag}: expected a number > 0, received {value!r}")
    return value


def _nonnegative(value, flag):
    if not math.isfinite(value) or value < 0:
        raise ShiprollInputError(f"{flag}: expected a number >= 0, received {value!r}")
    return value


def _finite(value, flag):
    if not math.isfinite(value):
        raise ShiprollInputError(f"{flag}: expected a finite number, received {value!r}")
    return value


def _frequencies(spec, flag="--frequencies", unit="rad/s"):
    """'start:stop:count' [``unit``] -> array, at most :data:`MAX_AXIS_POINTS` values."""
    import numpy as np

    from shiproll.descriptions.coupled import MAX_AXIS_POINTS

    try:
        start, stop, count = spec.split(":")
        start, stop, count = float(start), float(stop), int(count)
    except ValueError:
        raise ShiprollInputError(f"{flag}: expected START:STOP:COUNT in {unit}, received {spec!r}") from None
    if not (math.isfinite(start) and math.isfinite(stop) and 0 < start < stop and 2 <= count <= MAX_AXIS_POINTS):
        raise ShiprollInputError(f"{flag}: expected 0 < START < STOP and 2 <= COUNT <= {MAX_AXIS_POINTS}, received {spec!r}")
    return np.linspace(start, stop, count)


class InputFile(click.ParamType):
    """A FILE argument or option: the Path of an existing file, checked as the command line is parsed
    (a missing file or a folder is a one-line error naming it, and the option that gave it)."""

    name = "file"

    def convert(self, value, param, ctx):
        from shiproll.descriptions._input_files import check_input_file

        if ctx is not None and ctx.resilient_parsing:
            return Path(value)
        return check_input_file(value, param.opts[0] if isinstance(param, click.Option) else None)


INPUT_FILE = InputFile()
file_argument = click.argument("file", required=False, type=INPUT_FILE)

_OUTPUT_ERRORS = "shiproll.output_errors"


def output_check(check):
    """A click callback for an output path (--out, --plot) from ``check(value) -> value``: its error
    is held until the command has checked its other inputs (:func:`outputs_ready`), so that a
    mistyped FILE, key or flag is reported before any complaint about where the result goes."""

    def callback(ctx, param, value):
        if value is None or ctx.resilient_parsing:
            return value
        try:
            return check(value)
        except ShiprollInputError as exc:
            ctx.meta.setdefault(_OUTPUT_ERRORS, []).append(exc)
            return value

    return callback


def outputs_ready() -> None:
    """Raise the first output-path error that :func:`output_check` holds. A command calls it once its
    inputs (FILE and its contents, flags) are checked and just before its study runs: the inputs are
    reported first, a bad output path still before any work. Writing a result, and starting a progress
    report, call it too, so a command cannot write (or work long) past a bad path."""
    ctx = click.get_current_context(silent=True)
    errors = ctx.meta.pop(_OUTPUT_ERRORS, None) if ctx is not None else None
    if errors:
        raise errors[0]


class ShiprollCommand(click.Command):
    """A command whose output-path errors (:func:`output_check`) wait for :func:`outputs_ready`; one
    that never reaches it (it wrote nothing) still reports them when it ends."""

    def invoke(self, ctx):
        result = super().invoke(ctx)
        outputs_ready()
        return result


class ShiprollGroup(click.Group):
    """The command groups: their commands are :class:`ShiprollCommand`, their subgroups of this class."""

    command_class = ShiprollCommand
    group_class = type


class PresetOption(click.Option):
    """``--preset NAME``: accepts exactly the bundled presets of ``kinds`` (the registry of
    ``shiproll.descriptions.presets``); its help lists them, a wrong name is a one-line error
    listing them. ``shiproll presets list`` reads ``kinds`` to say which commands take a preset."""

    def __init__(self, *args, kinds=(), what="instead of FILE", **kwargs):
        from shiproll.descriptions.presets import expected_presets

        self.kinds = tuple(kinds)
        kwargs.setdefault("metavar", "NAME")
        kwargs.setdefault("help", f"Use {expected_presets(self.kinds)} {what} (see 'shiproll presets list').")
        super().__init__(*args, callback=self._check, **kwargs)

    def _check(self, ctx, param, value):
        from shiproll.descriptions.presets import check_preset

        if value is not None and not ctx.resilient_parsing:
            check_preset(value, self.kinds, self.opts[0])
        return value


def preset_option_for(*kinds, flag="--preset", what="instead of FILE"):
    """The ``--preset`` option of a command that takes presets of these kinds."""
    return click.option(flag, cls=PresetOption, kinds=kinds, what=what)


def _study_preset_option():
    from shiproll.descriptions.presets import STUDY

    return preset_option_for(STUDY)


preset_option = _study_preset_option()
hull_option = click.option(
    "--hull", type=INPUT_FILE,
    help="A [hull] TOML file (offsets or preset, and loading): displacement, GM, the GZ curve and the GM "
         "variation on the [waves] wave come from this hull, replacing [ship] gm, c3, c5, gz_table and [parametric].")
json_option = click.option("--json", "as_json", is_flag=True, help="Print a JSON summary (and nothing else) on stdout.")


def out_option(suffixes=(".nc", ".csv", ".png"), what="the result"):
    """``--out FILE``, checked (suffix, folder) before the study runs."""

    def check(value):
        from shiproll.interfaces.output import check_out_path

        return check_out_path(value, "--out", suffixes)

    kinds = suffixes[0] if len(suffixes) == 1 else f"{', '.join(suffixes[:-1])} or {suffixes[-1]}"
    return click.option("--out", type=click.Path(path_type=Path), callback=output_check(check), metavar="FILE",
                        help=f"Write {what} to this file ({kinds}); its folder must exist.")


@click.group(cls=ShiprollGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="shiproll")
def cli():
    """shiproll: roll stability of ships in waves.

    Mathieu/Floquet stability charts and thresholds of parametric roll, nonlinear roll and the
    stability of its steady response, linear stability of the equations of motion; U-tube
    anti-roll tanks and the analysis of their decay and forced-oscillation tests; hull
    hydrostatics, GZ and GM on waves, restoring coefficients. SI units and radians inside;
    degrees and knots only where a flag or key says so.
    """


def _note(message: str) -> None:
    """One line for the user on stderr (what long work is about to do, where it put its result), never
    on stdout, which --json keeps for its summary."""
    click.echo(f"shiproll: {message}", err=True)


def _progress_factory():
    """A context-manager factory giving a progress(done, total) callback on stderr: a bar on a
    terminal; elsewhere (a log file, a pipe, CI) plain lines, the label when work starts and a line
    every 10 % of it, so that nothing draws into a file that cannot show a bar."""

    class _Bar:
        def __init__(self, label="working"):
            outputs_ready()  # long work starts here: not past a bad output path
            self.label, self.bar, self.done, self.reported = label, None, 0, -1

        def __enter__(self):
            return self

        def __call__(self, done, total):
            if sys.stderr.isatty():
                if self.bar is None:
                    self.bar = click.progressbar(length=total, label=self.label, file=sys.stderr)
                    self.bar.__enter__()
                self.bar.update(done - self.done)
            else:
                tenth = int(10 * done / total) if total else 10
                if tenth > self.reported:
                    click.echo(f"shiproll: {self.label}: {10 * tenth} % ({done} of {total})", err=True)
                    self.reported = tenth
            self.done = done

        def __exit__(self, *exc):
            if self.bar is not None:
                self.bar.__exit__(*exc)
            self.bar, self.done, self.reported = None, 0, -1

    return _Bar
