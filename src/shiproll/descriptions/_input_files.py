"""Reading input files as text: one-line errors for a missing file, a folder, a file that cannot be
read and one that is not text (a NetCDF file given where a CSV or TOML file is expected), never a
traceback. Every reader of the descriptions (TOML study, hull, model and sweep files, CSV offsets
and records) goes through :func:`read_text`."""

import tomllib
from pathlib import Path

from shiproll.errors import ShiprollInputError


def check_input_file(path, flag: str | None = None) -> Path:
    """``path`` as a Path if it names an existing file (not a folder), else a one-line error naming
    it (and the ``flag`` that gave it, if any)."""
    path = Path(path)
    where = f"{flag}: {path}" if flag else f"{path}"
    try:
        is_dir, exists = path.is_dir(), path.exists()
    except OSError as exc:  # a folder on the way that may not be entered: pathlib raises, not False
        raise ShiprollInputError(f"{where}: cannot be read: {exc.strerror or exc}") from None
    if is_dir:
        raise ShiprollInputError(f"{where}: expected a file, received a folder")
    if not exists:
        raise ShiprollInputError(f"{where}: file not found")
    return path


def read_text(path, kind: str = "text") -> str:
    """The whole file as text (UTF-8, a byte-order mark dropped, line ends kept as written).

    ``kind`` names what is expected ("CSV", "TOML") in the message for a binary file.
    """
    path = check_input_file(path)
    try:
        with path.open(encoding="utf-8-sig", newline="") as fh:
            return fh.read()
    except PermissionError:
        raise ShiprollInputError(f"{path}: cannot be read: permission denied") from None
    except UnicodeDecodeError as exc:
        raise ShiprollInputError(f"{path}: expected {kind} text, received a binary file (not UTF-8 text at byte "
                                 f"{exc.start})") from None
    except OSError as exc:
        raise ShiprollInputError(f"{path}: cannot be read: {exc.strerror or exc}") from None


def read_toml(path) -> dict:
    """A TOML file as a dict (one-line errors as :func:`read_text`, and for TOML that does not parse)."""
    path = Path(path)
    try:
        return tomllib.loads(read_text(path, "TOML"))
    except tomllib.TOMLDecodeError as exc:
        raise ShiprollInputError(f"{path}: not valid TOML: {exc}") from None


def text_lines(path, kind: str = "CSV") -> list[str]:
    """The lines of a CSV file (line ends kept, for ``csv.reader``) without blank lines and ``#`` comments."""
    return [line for line in read_text(path, kind).splitlines(keepends=True) if line.strip() and not line.startswith("#")]
