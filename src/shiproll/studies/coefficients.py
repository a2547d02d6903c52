"""The third-order restoring of a hull (the Neves-Rodríguez form of Neves et al. (2007) eq. 1,
``shiproll.descriptions.restoring``) as a labelled result: its term table, its error against the
exact restoring at several wave amplitudes, the curves of the comparison figure, and the TOML file
that carries it (``polynomial_toml``, ``read_restoring_polynomial``).

Signs and units: those of ``shiproll.models.restoring`` (Z up, K port side up, M bow down; SI).
"""

import math
from pathlib import Path

import numpy as np
import xarray as xr

from shiproll import __version__
from shiproll.descriptions.restoring import (
    DEFAULT_FIT_RANGES,
    FORCE_UNITS,
    FORCES,
    VARIABLES,
    RestoringPolynomial,
    canonical_terms,
    check_term,
    symmetry_mask,
    term_name,
)
from shiproll.errors import ShiprollInputError
from shiproll.models.restoring import HydrostaticRestoring, fit_restoring_polynomial
from shiproll.studies.provenance import coordinate, library_versions, provenance

#: Amplitudes of the error table, as fractions of the fit's largest amplitude.
ERROR_AMPLITUDE_FRACTIONS = (0.0, 0.25, 0.5, 0.75, 1.0)
FORMAT = "shiproll restoring polynomial"
FORMAT_VERSION = 1


def error_table(restoring: HydrostaticRestoring, poly: RestoringPolynomial, amplitudes, samples: int = 512) -> xr.Dataset:
    """Error of the polynomial against the exact restoring at each wave amplitude [m].

    At each amplitude, ``samples`` states (a Sobol sequence of its own) fill the fit box
    (|z|, |phi|, |theta| up to the fit ranges, both signs of roll) and every wave phase; the RMS and
    the largest |polynomial - exact| of Z, K and M are divided by the largest |exact| of that force
    there.
    """
    from scipy.stats import qmc

    heave, roll, pitch, _ = poly.fit_ranges
    unit = qmc.Sobol(4, scramble=True, seed=7).random_base2(max(1, math.ceil(math.log2(samples))))[:samples]
    box = (2 * unit[:, :3] - 1) * [heave, roll, pitch]
    rms, worst = [], []
    for amplitude in amplitudes:
        states = np.column_stack([box, np.full(len(box), float(amplitude)), 2 * math.pi * unit[:, 3]])
        exact = restoring.forces_batch(states, poly.wave_length)
        error = poly.evaluate(*states.T).T - exact
        scale = np.abs(exact).max(axis=0)
        rms.append(np.sqrt(np.mean(error**2, axis=0)) / scale)
        worst.append(np.abs(error).max(axis=0) / scale)
    coords = {"force": list(FORCES), "amplitude": coordinate(np.asarray(amplitudes, float), "amplitude", "wave amplitude", "m")}
    return xr.Dataset({
        "rms_error": (("amplitude", "force"), np.array(rms), {"long_name": "RMS error of the polynomial / max |exact force|",
                                                             "units": "1"}),
        "max_error": (("amplitude", "force"), np.array(worst), {"long_name": "largest error of the polynomial / max "
                                                                "|exact force|", "units": "1"}),
    }, coords=coords)


def restoring_coefficients(restoring: HydrostaticRestoring, wave_length: float, *,
                           heave_range: float = DEFAULT_FIT_RANGES[0], roll_range: float = DEFAULT_FIT_RANGES[1],
                           pitch_range: float = DEFAULT_FIT_RANGES[2], max_amplitude: float = DEFAULT_FIT_RANGES[3],
                           samples: int = 1024) -> xr.Dataset:
    """The third-order restoring of the hull at one wave length [m], with its error table.

    The polynomial of :func:`shiproll.models.restoring.fit_restoring_polynomial` (its parameters),
    as a Dataset: ``coefficient`` (force, term) with the powers and harmonic of each term as
    coordinates, and ``rms_error``, ``max_error`` (amplitude, force) of :func:`error_table` at
    0, 1/4, 1/2, 3/4 and 1 of ``max_amplitude``. :func:`polynomial_from_dataset` reads it back.
    """
    poly = fit_restoring_polynomial(restoring, wave_length, heave_range=heave_range, roll_range=roll_range,
                                    pitch_range=pitch_range, max_amplitude=max_amplitude, samples=samples)
    amplitudes = [f * poly.fit_ranges[3] for f in ERROR_AMPLITUDE_FRACTIONS] if poly.fit_ranges[3] > 0 else [0.0]
    ds = polynomial_dataset(poly).merge(error_table(restoring, poly, amplitudes))
    ds.attrs.update(provenance("restoring_coefficients",
                               {"hull": restoring.hull.offsets.name, "wave_length": poly.wave_length,
                                "heave_range": heave_range, "roll_range": roll_range, "pitch_range": pitch_range,
                                "max_amplitude": max_amplitude},
                               {"samples": samples, "fit": "two-step linear least squares (upright, then the box)"}))
    return ds


def polynomial_dataset(poly: RestoringPolynomial) -> xr.Dataset:
    """The term table as a Dataset (force, term), its wave length and fit ranges in attrs."""
    terms = [term_name("F", e, h)[2:] for e, h in zip(poly.exponents.tolist(), poly.harmonic.tolist())]
    coords = {"force": list(FORCES), "term": terms, "harmonic": ("term", poly.harmonic,
                                                                 {"long_name": "0 constant, +m cos(m chi), -m sin(m chi)"})}
    coords |= {f"{v}_power": ("term", poly.exponents[:, i]) for i, v in enumerate(VARIABLES)}
    ds = xr.Dataset({"coefficient": (("force", "term"), poly.coefficients,
                                     {"long_name": "coefficient of z^i phi^j theta^k A^l h(chi) in Z [N], K, M [N m]"})},
                    coords=coords)
    ds.attrs.update({"wave_length": poly.wave_length, "heave_range": poly.fit_ranges[0], "roll_range": poly.fit_ranges[1],
                     "pitch_range": poly.fit_ranges[2], "max_amplitude": poly.fit_ranges[3], "source": poly.source})
    return ds


def polynomial_from_dataset(ds: xr.Dataset) -> RestoringPolynomial:
    """The :class:`RestoringPolynomial` of :func:`polynomial_dataset` or :func:`restoring_coefficients`."""
    exponents = np.column_stack([ds[f"{v}_power"].values for v in VARIABLES]).astype(np.int64)
    return RestoringPolynomial(exponents, ds["harmonic"].values.astype(np.int64), ds["coefficient"].sel(force=list(FORCES)).values,
                               ds.attrs["wave_length"], tuple(ds.attrs[k] for k in ("heave_range", "roll_range", "pitch_range",
                                                                                    "max_amplitude")),
                               ds.attrs.get("source", ""))


def polynomial_toml(poly: RestoringPolynomial, errors: xr.Dataset | None = None) -> str:
    """The polynomial as a TOML text, one line per term (force, powers, harmonic, value; SI).

    ``errors`` (:func:`error_table`), if given, is written in a [fit_error] table for the reader's
    information; :func:`read_restoring_polynomial` reads the [restoring] table back.
    """
    heave, roll, pitch, amplitude = poly.fit_ranges
    lines = [
        "# Third-order restoring of Neves & Rodriguez (Neves et al. 2007 eq. 1), written by shiproll.",
        "# F(z, phi, theta, A, chi) = sum of value * z^z phi^phi theta^theta A^A h(chi), F = Z [N], K [N m], M [N m]",
        "# on the ship: Z up, K port side up, M bow down; z [m] up, phi [rad] port up, theta [rad] bow down, about G;",
        "# A [m] the wave amplitude; h = 1 (harmonic 0), cos(m chi) (harmonic m), sin(m chi) (harmonic -m), chi the",
        "# wave phase at G: eta(x) = A cos(k (x - x_G) - chi). Terms left out are zero.",
        f"# shiproll {__version__}, libraries {library_versions()}",
        "",
        "[restoring]",
        f'format = "{FORMAT}"',
        f"version = {FORMAT_VERSION}",
        f"wave_length = {poly.wave_length!r}  # [m]",
        f"source = {_toml_string(poly.source)}",
        f"heave_range = {heave!r}  # [m], |z| of the fit",
        f"roll_range = {roll!r}  # [rad], |phi| of the fit",
        f"pitch_range = {pitch!r}  # [rad], |theta| of the fit",
        f"max_amplitude = {amplitude!r}  # [m], A from 0 to this",
        "terms = [",
    ]
    mask = symmetry_mask(poly.exponents)
    for f, force in enumerate(FORCES):
        for row in np.flatnonzero(mask[f]):
            e, h = poly.exponents[row].tolist(), int(poly.harmonic[row])
            powers = ", ".join(f"{v} = {p}" for v, p in zip(VARIABLES, e))
            lines.append(f'  {{ force = "{force}", {powers}, harmonic = {h:2d}, value = {float(poly.coefficients[f, row])!r} }},'
                         f"  # {term_name(force, e, h)}")
    lines.append("]")
    if errors is not None:
        lines += ["", "[fit_error]  # |polynomial - exact| / max |exact| over the fit box, at each amplitude",
                  f"amplitude = {[float(a) for a in errors['amplitude'].values]}"]
        for kind in ("rms", "max"):
            for force in FORCES:
                values = [round(float(v), 5) for v in errors[f"{kind}_error"].sel(force=force).values]
                lines.append(f"{kind}_{force} = {values}")
    return "\n".join(lines) + "\n"


def _toml_string(text: str) -> str:
    return '"' + str(text).replace("\\", "\\\\").replace('"', '\\"') + '"'


_TERM_KEYS = {"force", "harmonic", "value", *VARIABLES}
_RESTORING_KEYS = {"format", "version", "wave_length", "source", "heave_range", "roll_range", "pitch_range",
                   "max_amplitude", "terms"}


def _number(value, where):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ShiprollInputError(f"{where}: expected a finite number, received {value!r}")
    return float(value)


def read_restoring_polynomial(path) -> RestoringPolynomial:
    """Read a restoring file written by :func:`polynomial_toml` (or by hand in its form).

    Errors are one line naming the file, table and key. A coefficients file of the older form (a
    [calm] and a [wave] table fitted at one wave amplitude) is refused with how to regenerate it.
    """
    from shiproll.descriptions.files import read_toml

    path = Path(path)
    data = read_toml(path)
    if "restoring" not in data:
        if "calm" in data or "wave" in data:
            raise ShiprollInputError(
                f"{path}: an older coefficients file ([calm] and [wave] at one wave amplitude), not the third-order form "
                f"across amplitudes; regenerate it with 'shiproll hull coefficients ... --wave-length L --out {path.name}'")
        raise ShiprollInputError(f"{path}: missing table [restoring]")
    table = data["restoring"]
    where = f"{path} [restoring]"
    if not isinstance(table, dict):
        raise ShiprollInputError(f"{where}: expected a table")
    if unknown := sorted(set(table) - _RESTORING_KEYS):
        raise ShiprollInputError(f"{where}: unknown key {unknown[0]!r}; expected {sorted(_RESTORING_KEYS)}")
    if table.get("format", FORMAT) != FORMAT or table.get("version", FORMAT_VERSION) != FORMAT_VERSION:
        raise ShiprollInputError(f"{where}: format, version: expected {FORMAT!r} version {FORMAT_VERSION}, received "
                                 f"{table.get('format')!r} version {table.get('version')!r}")
    for key in ("wave_length", "terms"):
        if key not in table:
            raise ShiprollInputError(f"{where}: missing key {key!r}")
    wave_length = _number(table["wave_length"], f"{where}: wave_length")
    ranges = tuple(_number(table.get(k, v), f"{where}: {k}") for k, v in
                   zip(("heave_range", "roll_range", "pitch_range", "max_amplitude"), DEFAULT_FIT_RANGES))
    exponents, harmonic = canonical_terms()
    index = {(tuple(e), h): row for row, (e, h) in enumerate(zip(exponents.tolist(), harmonic.tolist()))}
    coefficients = np.zeros((3, len(harmonic)))
    given = set()
    terms = table["terms"]
    if not isinstance(terms, list):
        raise ShiprollInputError(f"{where}: terms: expected an array of {{ force, z, phi, theta, A, harmonic, value }}")
    for n, term in enumerate(terms):
        at = f"{where} terms[{n}]"
        if not isinstance(term, dict):
            raise ShiprollInputError(f"{at}: expected {{ force, z, phi, theta, A, harmonic, value }}, received {term!r}")
        if unknown := sorted(set(term) - _TERM_KEYS):
            raise ShiprollInputError(f"{at}: unknown key {unknown[0]!r}; expected {sorted(_TERM_KEYS)}")
        if "force" not in term or "value" not in term:
            raise ShiprollInputError(f"{at}: expected keys force and value")
        powers = []
        for v in VARIABLES + ("harmonic",):
            p = term.get(v, 0)
            if isinstance(p, bool) or not isinstance(p, int):
                raise ShiprollInputError(f"{at}: {v}: expected an integer, received {p!r}")
            powers.append(p)
        *powers, h = powers
        check_term(term["force"], powers, h, at)
        key = (FORCES.index(term["force"]), index[(tuple(powers), h)])
        if key in given:
            raise ShiprollInputError(f"{at}: {term_name(term['force'], powers, h)} is given twice")
        given.add(key)
        coefficients[key] = _number(term["value"], f"{at}: value")
    return RestoringPolynomial(exponents, harmonic, coefficients, wave_length, ranges,
                               str(table.get("source", "")) or f"file {path.name}")


def model_against_exact(restoring: HydrostaticRestoring, poly: RestoringPolynomial, points: int = 41,
                        wave_amplitude: float | None = None) -> xr.Dataset:
    """Exact restoring and the polynomial along each axis in calm water (Z along z, K along phi, M
    along theta, over the fit ranges), and K along phi in the wave at chi = 0 (crest at G) and
    chi = pi (trough at G) at ``wave_amplitude`` [m] (default half the fit's largest), for the figure.
    """
    heave, roll, pitch, largest = poly.fit_ranges
    out = {}
    for axis, span, force in (("z", heave, "Z"), ("phi", roll, "K"), ("theta", pitch, "M")):
        values = np.linspace(-span, span, points)
        states = np.zeros((points, 5))
        states[:, ("z", "phi", "theta").index(axis)] = values
        f = FORCES.index(force)
        units = {"units": FORCE_UNITS[force]}
        out[f"{force}_exact_along_{axis}"] = (f"{axis}_axis", restoring.forces_batch(states)[:, f], units)
        out[f"{force}_cubic_along_{axis}"] = (f"{axis}_axis", poly.evaluate(*states.T)[f], units)
    amplitude = 0.5 * largest if wave_amplitude is None else float(wave_amplitude)
    wave = {}
    if amplitude > 0:
        phi = np.linspace(-roll, roll, points)
        for label, chi in (("crest", 0.0), ("trough", math.pi)):
            states = np.column_stack([np.zeros(points), phi, np.zeros(points), np.full(points, amplitude), np.full(points, chi)])
            wave[f"K_exact_{label}"] = ("phi_axis", restoring.forces_batch(states, poly.wave_length)[:, 1], {"units": "N m"})
            wave[f"K_cubic_{label}"] = ("phi_axis", poly.evaluate(*states.T)[1], {"units": "N m"})
    coords = {f"{a}_axis": coordinate(np.linspace(-s, s, points), f"{a}_axis", a, "m" if a == "z" else "rad")
              for a, s in (("z", heave), ("phi", roll), ("theta", pitch))}
    ds = xr.Dataset(out | wave, coords=coords)
    ds.attrs.update({"wave_length": poly.wave_length, "wave_amplitude": amplitude, "hull": restoring.hull.offsets.name})
    return ds
