"""Hydrodynamic coefficients in heave, roll and pitch: added mass and radiation damping (read by the
coupled model at the encounter frequency) and the wave diffraction force (at the absolute wave
frequency), computed with Capytaine (extra ``bem``) on a panel mesh of the wetted hull built from
the offsets, cached on disk; the bundled trawler-like ship ships precomputed values with their
provenance, so nothing needs a BEM run to use it.

Axes of the BEM problems: origin in the calm waterplane above the centre of gravity (x_G, 0, KG),
z up; rotations about G. Dofs "Heave", "Roll", "Pitch"; Capytaine's "Pitch" is the rotation about
+y, which takes the bow (+x) down: shiproll's pitch, bow down positive. SI units: added mass
[kg, kg m, kg m^2], damping [kg/s, kg m/s, kg m^2/s], forces per unit wave amplitude [N/m, N m/m].

Wave forces are stored in the phase convention of ``shiproll.descriptions.hydrodynamics``
(f = Re(A F exp(i chi)), eta = A cos(k |cos beta| (x - x_G) - chi) along the hull). Capytaine
writes f = Re(A X exp(-i w t)) for an incident elevation Re(A exp(i k (x cos beta + y sin beta)
- i w t)); with chi = sign(cos beta) w t that is F = X in head seas (cos beta < 0) and F = conj(X)
in following seas (cos beta > 0). Capytaine's heading beta is shiproll's: pi = head seas, the
wave travelling toward -x.
"""

import hashlib
import json
import math
import os
from contextlib import nullcontext
from importlib.resources import files
from pathlib import Path

import numpy as np
import xarray as xr

from shiproll.descriptions.hull import HullOffsets
from shiproll.descriptions.hydrodynamics import HEADING_TOLERANCE, RadiationTable
from shiproll.descriptions.panels import waterplane_lid, wetted_panels
from shiproll.errors import ShiprollInputError
from shiproll.models.hydrostatics import hydrostatics
from shiproll.studies.provenance import coordinate, provenance

DOFS = ("Heave", "Roll", "Pitch")


def default_cache_dir() -> Path:
    """``$SHIPROLL_CACHE`` or ``~/.cache/shiproll``."""
    return Path(os.environ.get("SHIPROLL_CACHE", Path.home() / ".cache" / "shiproll"))


def _quads(faces):
    """Capytaine takes quadrilaterals: a collapsed quad becomes a triangle with a repeated vertex."""
    out = []
    for q in faces:
        unique = list(dict.fromkeys(int(v) for v in q))
        out.append(unique + [unique[-1]] if len(unique) == 3 else [int(v) for v in q])
    return np.array(out, dtype=np.int64)


def _wave_inputs(wave_frequencies, headings):
    """Checked absolute wave frequencies [rad/s] and headings [rad] of the diffraction problems."""
    wave = np.atleast_1d(np.asarray(wave_frequencies, dtype=float))
    if wave.ndim != 1 or np.any(~np.isfinite(wave)) or np.any(wave <= 0):
        raise ShiprollInputError(f"wave_frequencies: expected values > 0 rad/s, received {wave.tolist()}")
    beta = np.atleast_1d(np.asarray(headings, dtype=float))
    if (beta.ndim != 1 or beta.size < 1 or np.any(~np.isfinite(beta)) or np.any(beta < 0)
            or np.any(beta > math.pi + HEADING_TOLERANCE) or np.any(np.abs(np.cos(beta)) < HEADING_TOLERANCE)):
        raise ShiprollInputError(f"headings: expected values in [0, pi] rad other than beam seas (pi/2), received {beta.tolist()}")
    return wave, beta


def _shiproll_forces(forces: dict, heading: float) -> np.ndarray:
    """Capytaine's complex forces {dof: X} (exp(-i w t)) as shiproll's (heave, roll, pitch) (exp(i chi),
    chi = sign(cos beta) w t): X in head seas, conj(X) in following seas; the dofs' senses are the same."""
    values = np.array([complex(forces[d]) for d in DOFS])
    return values if math.cos(heading) < 0 else np.conj(values)


def capytaine_coefficients(offsets: HullOffsets, kg: float, frequencies, draft: float | None = None,
                           displacement: float | None = None, density: float = 1025.0, panel_size: float = 0.7,
                           cache_dir: Path | None = None, wave_frequencies=None,
                           headings=(math.pi, 0.0), lid: bool = True, progress=None, notify=None) -> xr.Dataset:
    """Added mass and radiation damping by Capytaine's BEM, and with ``wave_frequencies`` the
    diffraction and Froude-Krylov forces.

    Parameters
    ----------
    offsets : HullOffsets
        The hull.
    kg : float
        Height of G above the baseline [m].
    frequencies : array
        Radiation frequencies [rad/s] (the coupled model reads them at the encounter frequency).
    draft, displacement : float, optional
        The loading [m] or [kg], exactly one.
    density : float
        Water density [kg/m^3].
    panel_size : float
        Largest panel length [m].
    cache_dir : Path, optional
        Cache folder (default ``$SHIPROLL_CACHE`` or ``~/.cache/shiproll``).
    wave_frequencies : array, optional
        Absolute wave frequencies [rad/s] of the diffraction problems (zero speed); None: radiation only.
    headings : sequence of float
        Wave headings beta [rad] of the diffraction problems: pi head seas, 0 following seas.
    lid : bool
        Panel the calm waterplane inside the hull (:func:`~shiproll.descriptions.panels.waterplane_lid`)
        so that Capytaine removes the irregular frequencies; False: the hull alone, whose results
        are wrong near the irregular frequencies (for the trawler-like hull from about 2.3 rad/s).
    progress : callable or None
        ``progress(label)`` returning a context manager that gives a ``(done, total)`` callback (the
        CLI's progress on stderr), entered only when Capytaine runs and called after each frequency.
    notify : callable or None
        ``notify(message)``, one line each: when Capytaine runs, what it computes, for which hull and
        loading, and where the result will be cached (before), and that it is cached there (after);
        when the cache answers, the file it read.

    Returns
    -------
    xr.Dataset
        ``added_mass`` and ``radiation_damping`` (frequency, influenced_dof, radiating_dof); with
        waves, ``diffraction_force_real``/``_imag`` and ``froude_krylov_force_real``/``_imag``
        (heading, wave_frequency, influenced_dof) per unit wave amplitude, in the phase convention of
        ``shiproll.descriptions.hydrodynamics``. Capytaine's Froude-Krylov force integrates the
        incident wave's linear pressure rho g exp(k z) eta over the wetted hull; it is kept for
        reference only (the coupled model takes its Froude-Krylov part from the hydrostatic restoring).

    Notes
    -----
    The excitation is the "Froude-Krylov plus diffraction" wave forcing of Neves et al. (2007) eq. 1.
    Irregular frequencies: the integral equation of the hull's surface alone fails at the
    eigenfrequencies of the water that would fill the hull up to the waterline (their sloshing
    modes), which pollutes the coefficients near them; a lid on the waterplane inside the hull
    (Capytaine's extended boundary integral equation) removes them.
    Cached under ``cache_dir`` by a hash of the panel mesh (with the lid's), the frequencies (and
    wave frequencies and headings when asked), G, the density and the Capytaine version: a second
    call with the same inputs reads the NetCDF instead of solving.
    """
    try:
        import capytaine as cpt
        from capytaine.bem.airy_waves import froude_krylov_force
    except ImportError:
        raise ShiprollInputError("the BEM path needs the 'bem' extra: pip install 'shiproll[bem]'") from None
    h = hydrostatics(offsets, kg, draft, displacement, density)
    w = np.atleast_1d(np.asarray(frequencies, dtype=float))
    if np.any(~np.isfinite(w)) or np.any(w <= 0):
        raise ShiprollInputError(f"frequencies: expected values > 0 rad/s, received {w.tolist()}")
    waves = _wave_inputs(wave_frequencies, headings) if wave_frequencies is not None else None
    origin = np.array([h["lcb"], 0.0, h["draft"]])
    verts, faces = wetted_panels(offsets, h["draft"], panel_size)
    verts = verts - origin
    z_g = kg - h["draft"]
    digest = hashlib.sha256()
    for arr in (np.round(verts, 9), faces, np.round(w, 12)):
        digest.update(np.ascontiguousarray(arr).tobytes())
    digest.update(json.dumps([round(z_g, 9), density, cpt.__version__]).encode())
    if lid:
        lid_verts, lid_faces = waterplane_lid(offsets, h["draft"], panel_size)
        lid_verts = lid_verts - origin
        for arr in (np.round(lid_verts, 9), lid_faces):
            digest.update(np.ascontiguousarray(arr).tobytes())
    if waves is not None:  # radiation-only runs keep the key they had before diffraction existed
        for arr in waves:
            digest.update(np.ascontiguousarray(np.round(arr, 12)).tobytes())
    cache = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    path = cache / f"bem-{digest.hexdigest()[:20]}.nc"
    loading = f"{offsets.name} at draft {h['draft']:.4g} m, KG {kg:.4g} m"
    what = "added mass and radiation damping" + (" and the wave diffraction forces" if waves is not None else "")
    if path.exists():
        if notify is not None:
            notify(f"{what} of {loading}: read from the cache {path}")
        with xr.open_dataset(path, engine="h5netcdf") as cached:
            return cached.load()
    solved_at = np.union1d(w, waves[0]) if waves is not None else np.unique(w)
    if notify is not None:
        notify(f"computing {what} with Capytaine for {loading} ({len(faces)} panels), {solved_at.size} frequencies: "
               f"no cached table for this hull and loading; it will be cached in {path}")
    mesh = cpt.Mesh(vertices=verts, faces=_quads(faces), name="wetted hull")
    lid_mesh = cpt.Mesh(vertices=lid_verts, faces=_quads(lid_faces), name="waterplane lid") if lid else None
    body = cpt.FloatingBody(mesh=mesh, lid_mesh=lid_mesh, dofs=cpt.rigid_body_dofs(rotation_center=(0, 0, z_g)),
                            center_of_mass=(0, 0, z_g))
    problems = [cpt.RadiationProblem(body=body, radiating_dof=d, omega=float(om), rho=density) for d in DOFS for om in w]
    if waves is not None:
        problems += [cpt.DiffractionProblem(body=body, omega=float(om), wave_direction=float(beta), rho=density)
                     for beta in waves[1] for om in waves[0]]
    solver, results = cpt.BEMSolver(), []
    with (progress(f"Capytaine, {solved_at.size} frequencies") if progress is not None else nullcontext()) as done:
        for k, omega in enumerate(solved_at, start=1):  # Capytaine reuses its influence matrices within one frequency
            results += solver.solve_all([p for p in problems if p.omega == omega], progress_bar=False)
            if done is not None:
                done(k, solved_at.size)
    radiation = [r for r in results if isinstance(r.problem, cpt.RadiationProblem)]
    result = cpt.assemble_dataset(radiation)
    sel = dict(radiating_dof=list(DOFS), influenced_dof=list(DOFS))
    dims = ("frequency", "influenced_dof", "radiating_dof")
    data = {"added_mass": (dims, result["added_mass"].sel(**sel).transpose("omega", "influenced_dof", "radiating_dof").values,
                           {"long_name": "added mass (heave kg, roll kg m^2, coupling kg m)", "units": "SI"}),
            "radiation_damping": (dims, result["radiation_damping"].sel(**sel).transpose("omega", "influenced_dof",
                                                                                         "radiating_dof").values,
                                  {"long_name": "radiation damping", "units": "SI"})}
    coords = {"frequency": coordinate(w, "frequency", "encounter frequency", "rad/s"),
              "influenced_dof": list(DOFS), "radiating_dof": list(DOFS)}
    settings = {"solver": f"capytaine {cpt.__version__}", "panels": int(len(faces)), "panel_size": panel_size,
                "lid_panels": int(len(lid_faces)) if lid else 0}
    source = (f"computed with capytaine {cpt.__version__} on {len(faces)} panels built from the offsets, "
              + (f"irregular frequencies removed by a lid of {len(lid_faces)} panels on the waterplane" if lid
                 else "no lid (irregular frequencies not removed)"))
    if waves is not None:
        wave, beta = waves
        diffraction = [r for r in results if isinstance(r.problem, cpt.DiffractionProblem)]
        shape = (beta.size, wave.size, len(DOFS))
        diff, fk = np.zeros(shape, dtype=complex), np.zeros(shape, dtype=complex)
        for r in diffraction:  # solve_all keeps the order of the problems: headings outer, frequencies inner
            i = int(np.argmin(np.abs(beta - r.problem.wave_direction)))
            j = int(np.argmin(np.abs(wave - r.problem.omega)))
            diff[i, j] = _shiproll_forces(r.forces, beta[i])
            fk[i, j] = _shiproll_forces(froude_krylov_force(r.problem), beta[i])
        data.update(_excitation_variables(diff, fk))
        coords.update(_wave_coordinates(wave, beta))
        settings.update({"wave_frequencies": wave, "headings": beta, "diffraction": "zero speed, absolute wave frequency"})
        source += "; diffraction at zero speed at the absolute wave frequency"
    ds = xr.Dataset(data, coords=coords, attrs={
        **provenance("hydrodynamic_coefficients", {"hull": offsets.name, "kg": kg, "draft": h["draft"], "density": density},
                     settings),
        "source": source})
    if waves is not None:
        ds.attrs["excitation_phase_convention"] = PHASE_CONVENTION
    cache.mkdir(parents=True, exist_ok=True)
    ds.to_netcdf(path, engine="h5netcdf")
    if notify is not None:
        notify(f"{what} of {loading}: cached in {path} (a later run with this hull and loading reads it)")
    return ds


PHASE_CONVENTION = ("force per unit wave amplitude F = real + i imag: f = Re(A F exp(i chi)) when the elevation along "
                    "the hull is eta = A cos(k |cos heading| (x - x_G) - chi); chi = sign(cos heading) w_e t "
                    "(head seas: chi = -w_e t); heading pi = head seas")
EXCITATION_DIMS = ("heading", "wave_frequency", "influenced_dof")


def _wave_coordinates(wave, beta):
    return {"wave_frequency": coordinate(wave, "wave_frequency", "absolute wave frequency", "rad/s"),
            "heading": coordinate(beta, "heading", "wave heading (pi: head seas, 0: following seas)", "rad")}


def _excitation_variables(diffraction, froude_krylov=None):
    """Complex forces (heading, wave_frequency, dof) as real and imaginary NetCDF variables."""
    out = {}
    for name, values, long_name in (("diffraction_force", diffraction, "diffraction force per unit wave amplitude"),
                                    ("froude_krylov_force", froude_krylov,
                                     "Froude-Krylov force per unit wave amplitude (Capytaine, for reference)")):
        if values is None:
            continue
        for part, take in (("real", np.real), ("imag", np.imag)):
            out[f"{name}_{part}"] = (EXCITATION_DIMS, take(values),
                                     {"long_name": f"{long_name}, {part} part", "units": "N/m (heave), N m/m (roll, pitch)"})
    return out


def precomputed_trawler() -> xr.Dataset:
    """The bundled trawler-like ship's coefficients (provenance in attrs ``source`` and ``inputs``)."""
    with xr.open_dataset(str(files("shiproll") / "data" / "trawler_hydrodynamics.nc"), engine="h5netcdf") as ds:
        return ds.load()


# radiation up to 3.6 w_4 = 3.1 rad/s of encounter; diffraction at the absolute wave frequencies of
# those encounter frequencies at Froude numbers up to 0.3 in head seas
TRAWLER_FREQUENCIES = np.round(np.linspace(0.3, 3.4, 32), 10)  # [rad/s] radiation, steps of 0.1
TRAWLER_WAVE_FREQUENCIES = np.round(np.linspace(0.4, 3.4, 31), 10)  # [rad/s] diffraction, steps of 0.1
TRAWLER_HEADINGS = (math.pi, 0.0)  # head and following seas
TRAWLER_PANEL_SIZE = 0.7  # [m]: 593 hull panels and a lid of 319


def trawler_table(cache_dir: Path | None = None) -> xr.Dataset:
    """Compute the bundled trawler table: the loading of ``data/trawler_hull.toml``, radiation at
    0.3 .. 3.4 rad/s, diffraction at 0.4 .. 3.4 rad/s in head and following seas, 0.7 m panels and a
    lid on the waterplane (irregular frequencies removed).

    To regenerate the bundled file (about a minute), from the repository root::

        PYTHONPATH=src python -c "from shiproll.studies.hydrodynamics import trawler_table; \
            trawler_table().to_netcdf('src/shiproll/data/trawler_hydrodynamics.nc', engine='h5netcdf')"
    """
    from shiproll.descriptions.files import hull_loading_file

    loading = hull_loading_file(files("shiproll") / "data" / "trawler_hull.toml")
    return capytaine_coefficients(loading.offsets, loading.kg, TRAWLER_FREQUENCIES, loading.draft, loading.displacement,
                                  loading.density, TRAWLER_PANEL_SIZE, cache_dir, TRAWLER_WAVE_FREQUENCIES, TRAWLER_HEADINGS)


def radiation_table(ds: xr.Dataset) -> RadiationTable:
    """The plain-array :class:`~shiproll.descriptions.hydrodynamics.RadiationTable` of a coefficients
    Dataset (bundled, computed by :func:`capytaine_coefficients` or a user's table); without
    diffraction variables its diffraction is None."""
    for name in ("added_mass", "radiation_damping"):
        if name not in ds:
            raise ShiprollInputError(f"hydrodynamic table: missing variable {name!r}")
    order = ("frequency", "influenced_dof", "radiating_dof")
    sel = dict(influenced_dof=list(DOFS), radiating_dof=list(DOFS))
    waves = {}
    if "diffraction_force_real" in ds:
        dof = dict(influenced_dof=list(DOFS))
        force = (ds["diffraction_force_real"].sel(**dof).transpose(*EXCITATION_DIMS).values
                 + 1j * ds["diffraction_force_imag"].sel(**dof).transpose(*EXCITATION_DIMS).values)
        waves = {"wave_frequency": ds["wave_frequency"].values, "headings": ds["heading"].values, "diffraction": force}
    return RadiationTable(frequency=ds["frequency"].values,
                          added_mass=ds["added_mass"].sel(**sel).transpose(*order).values,
                          damping=ds["radiation_damping"].sel(**sel).transpose(*order).values,
                          source=str(ds.attrs.get("source", "unknown")), **waves)


def coefficients_at(ds: xr.Dataset, frequency: float) -> dict:
    """a33, a44, a55, a35, ..., b55 at one frequency (linear interpolation inside the table)."""
    added, damping = radiation_table(ds).at(frequency)
    out = {}
    for short, values in (("a", added), ("b", damping)):
        for i in range(3):
            for j in range(3):
                out[f"{short}{'345'[i]}{'345'[j]}"] = float(values[i, j])
    return out


COLUMN_UNITS = {"a33": "kg", "a44": "kg m^2", "a55": "kg m^2", "a35": "kg m", "a53": "kg m", "b33": "kg/s",
                "b44": "kg m^2/s", "b55": "kg m^2/s", "b35": "kg m/s", "b53": "kg m/s"}


def radiation_columns(ds: xr.Dataset) -> xr.Dataset:
    """The radiation coefficients of a coefficients Dataset as one variable per coefficient on the
    frequency alone: a33, a44, a55, a35, a53, b33, b44, b55, b35, b53, the keys of a user's table
    (the roll couplings vanish for a hull symmetric port to starboard); for a CSV of one row per
    frequency. The diffraction and Froude-Krylov forces are left out."""
    table = radiation_table(ds)
    index = {"3": 0, "4": 1, "5": 2}
    data = {}
    for key, units in COLUMN_UNITS.items():
        values = (table.added_mass if key[0] == "a" else table.damping)[:, index[key[1]], index[key[2]]]
        data[key] = ("frequency", np.array(values), {"units": units})
    return xr.Dataset(data, coords={"frequency": ds["frequency"]}, attrs=dict(ds.attrs))


TABLE_KEYS = ("frequency", "a33", "a44", "a55", "a35", "a53", "b33", "b44", "b55", "b35", "b53", "source",
              "wave_frequency", "diffraction")
DIFFRACTION_KEYS = ("heading_deg", "heave_real", "heave_imag", "roll_real", "roll_imag", "pitch_real", "pitch_imag")


def _numbers(m: dict, key: str, source: str, size: int | None = None) -> np.ndarray:
    try:
        v = np.asarray(m[key], dtype=float)
    except (TypeError, ValueError):
        raise ShiprollInputError(f"{source}: {key}: expected a list of numbers, received {m[key]!r}") from None
    if v.ndim != 1 or (size is not None and v.size != size) or np.any(~np.isfinite(v)):
        raise ShiprollInputError(f"{source}: {key}: expected {size if size is not None else 'a list of'} finite values, "
                                 f"received {m[key]!r}")
    return v


def _user_diffraction(m: dict, source: str):
    """wave_frequency [rad/s] and the [[hydrodynamics.diffraction]] tables: (wave, headings [rad], forces)."""
    if ("wave_frequency" in m) != ("diffraction" in m):
        given, missing = ("wave_frequency", "diffraction") if "wave_frequency" in m else ("diffraction", "wave_frequency")
        raise ShiprollInputError(f"{source}: {given} is given but {missing} is missing; give both or neither")
    wave = _numbers(m, "wave_frequency", source)
    if wave.size < 1 or np.any(wave <= 0) or np.any(np.diff(wave) <= 0):
        raise ShiprollInputError(f"{source}: wave_frequency: expected increasing values > 0 rad/s, received {m['wave_frequency']!r}")
    tables = m["diffraction"]
    if not isinstance(tables, list) or not tables or not all(isinstance(t, dict) for t in tables):
        raise ShiprollInputError(f"{source}: diffraction: expected [[hydrodynamics.diffraction]] tables, received {tables!r}")
    from shiproll.descriptions._checks import no_unknown_keys, number

    headings, forces = [], []
    for n, t in enumerate(tables):
        where = f"{source} diffraction[{n}]"
        no_unknown_keys(t, DIFFRACTION_KEYS, where)
        for key in ("heading_deg", "heave_real", "heave_imag", "pitch_real", "pitch_imag"):
            if key not in t:
                raise ShiprollInputError(f"{where}: missing key {key!r}")
        heading = number(t["heading_deg"], "heading_deg", where, ge=0, le=180)
        if abs(heading - 90) < 1e-6:
            raise ShiprollInputError(f"{where}: heading_deg: beam seas (90) have no wave pattern along the ship; "
                                     "give head (180) or following (0) seas")
        headings.append(math.radians(heading))
        row = [_numbers(t, f"{d}_real", where, wave.size) + 1j * _numbers(t, f"{d}_imag", where, wave.size)
               if f"{d}_real" in t or f"{d}_imag" in t else np.zeros(wave.size, dtype=complex)
               for d in ("heave", "roll", "pitch")]
        forces.append(np.column_stack(row))
    return wave, np.array(headings), np.array(forces)


def user_coefficients(m: dict, source: str) -> xr.Dataset:
    """A user's table: [hydrodynamics] with ``frequency`` [rad/s] and lists a33, a44, a55, b33, b44,
    b55 (required) and a35, a53, b35, b53 (optional, default 0), SI, one value per frequency;
    ``source`` says where the numbers come from.

    Optionally the diffraction force: ``wave_frequency`` [rad/s] (absolute) and one
    ``[[hydrodynamics.diffraction]]`` table per heading with ``heading_deg`` (180 head seas, 0
    following seas), ``heave_real``, ``heave_imag``, ``pitch_real``, ``pitch_imag`` (required) and
    ``roll_real``, ``roll_imag`` (optional, default 0), per unit wave amplitude [N/m, N m/m], one
    value per wave frequency, in the phase convention of ``shiproll.descriptions.hydrodynamics``
    (f = Re(A F exp(i chi)), eta = A cos(k (x - x_G) - chi) along the hull).
    """
    from shiproll.descriptions._checks import no_unknown_keys

    no_unknown_keys(m, TABLE_KEYS, source)
    try:
        w = np.asarray(m["frequency"], dtype=float)
    except KeyError:
        raise ShiprollInputError(f"{source}: missing key 'frequency'") from None
    except (TypeError, ValueError):
        raise ShiprollInputError(f"{source}: frequency: expected a list of numbers, received {m['frequency']!r}") from None
    if w.ndim != 1 or w.size < 1 or np.any(~np.isfinite(w)) or np.any(w <= 0) or np.any(np.diff(w) <= 0):
        raise ShiprollInputError(f"{source}: frequency: expected increasing values > 0 rad/s, received {m['frequency']!r}")

    def column(key, required):
        if key not in m:
            if required:
                raise ShiprollInputError(f"{source}: missing key {key!r}")
            return np.zeros(w.size)
        v = _numbers(m, key, source, w.size)
        if key[1] == key[2] and np.any(v < 0):
            raise ShiprollInputError(f"{source}: {key}: a diagonal coefficient must be >= 0, received {v.min():g}")
        return v

    a = np.zeros((w.size, 3, 3))
    b = np.zeros((w.size, 3, 3))
    index = {"3": 0, "4": 1, "5": 2}
    for key in ("a33", "a44", "a55", "b33", "b44", "b55", "a35", "a53", "b35", "b53"):
        target = a if key[0] == "a" else b
        target[:, index[key[1]], index[key[2]]] = column(key, key[1] == key[2])
    dims = ("frequency", "influenced_dof", "radiating_dof")
    data = {"added_mass": (dims, a, {"long_name": "added mass", "units": "SI"}),
            "radiation_damping": (dims, b, {"long_name": "radiation damping", "units": "SI"})}
    coords = {"frequency": coordinate(w, "frequency", "encounter frequency", "rad/s"),
              "influenced_dof": list(DOFS), "radiating_dof": list(DOFS)}
    attrs = {**provenance("hydrodynamic_coefficients", {"table": source}, {"solver": "given by the user"}),
             "source": str(m.get("source", f"given by the user in {source}"))}
    if "wave_frequency" in m or "diffraction" in m:
        wave, headings, forces = _user_diffraction(m, source)
        if np.unique(np.round(headings, 9)).size != headings.size:
            raise ShiprollInputError(f"{source}: diffraction: two tables give the same heading_deg "
                                     f"{sorted(np.degrees(headings).round(6).tolist())}")
        data.update(_excitation_variables(forces))
        coords.update(_wave_coordinates(wave, headings))
        attrs["excitation_phase_convention"] = PHASE_CONVENTION
    return xr.Dataset(data, coords=coords, attrs=attrs)
