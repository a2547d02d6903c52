"""Heave and pitch at forward speed: the Salvesen-Tuck-Faltinsen (1970) speed terms of the radiation
coefficients and of the pitch diffraction moment (``shiproll.models.forward_speed``), their use in the
coupled model (on by default at Fn > 0, off with radiation = "zero-speed"), and a physical check of each."""

import json
import math
from dataclasses import replace

import numpy as np
import pytest
import xarray as xr

from shiproll.descriptions.constants import GRAVITY
from shiproll.descriptions.coupled import load_model_file
from shiproll.descriptions.presets import COUPLED, preset_path
from shiproll.models import coupled as kernel
from shiproll.models.forward_speed import diffraction_at_speed, salvesen_tuck_faltinsen
from shiproll.studies.coupled import exact_linear_terms, linear_heave_pitch, parameter_columns, resolve_model
from shiproll.studies.coupled_design import without_tank

from cli_helpers import one_line_error, run

RNG = np.random.default_rng(1970)


def _coefficients():
    """Zero-speed added mass and damping with every entry nonzero and distinct (3 x 3)."""
    return RNG.uniform(1.0, 9.0, (3, 3)) * 1e4, RNG.uniform(1.0, 9.0, (3, 3)) * 1e3


def test_speed_terms_against_the_formulas_of_salvesen_tuck_faltinsen():
    """STF 1970 Table 1 (heave, pitch; no transom terms), written out entry by entry."""
    a0, b0 = _coefficients()
    u, w = 4.3, 1.7
    a, b = salvesen_tuck_faltinsen(a0, b0, u, w)
    expected_a, expected_b = a0.copy(), b0.copy()
    expected_a[0, 2] = a0[0, 2] - u * b0[0, 0] / (w * w)
    expected_a[2, 0] = a0[2, 0] + u * b0[0, 0] / (w * w)
    expected_a[2, 2] = a0[2, 2] + u * u * a0[0, 0] / (w * w)
    expected_b[0, 2] = b0[0, 2] + u * a0[0, 0]
    expected_b[2, 0] = b0[2, 0] - u * a0[0, 0]
    expected_b[2, 2] = b0[2, 2] + u * u * b0[0, 0] / (w * w)
    np.testing.assert_allclose(a, expected_a, rtol=1e-14)
    np.testing.assert_allclose(b, expected_b, rtol=1e-14)
    # heave's own coefficients and everything roll are those at zero speed
    assert a[0, 0] == a0[0, 0] and b[0, 0] == b0[0, 0]
    np.testing.assert_array_equal(a[1], a0[1])
    np.testing.assert_array_equal(b[:, 1], b0[:, 1])


def test_at_zero_speed_the_coefficients_are_the_zero_speed_ones():
    a0, b0 = _coefficients()
    a, b = salvesen_tuck_faltinsen(a0, b0, 0.0, 0.9)
    np.testing.assert_array_equal(a, a0)
    np.testing.assert_array_equal(b, b0)
    force = np.array([3e4 - 2e4j, 1e2 + 5j, -7e4 + 1e4j])
    np.testing.assert_array_equal(diffraction_at_speed(force, 0.0, 0.9, -1.0), force)


def _mean_power(a, b, q, w, samples=64):
    """The mean power the radiation force -(A q'' + B q') takes from the motion q(t) = Re(q e^{i w t}),
    averaged over one period by sampling the period (independent of any complex algebra)."""
    t = np.arange(samples) * 2 * math.pi / (w * samples)
    phase = np.exp(1j * w * t)
    velocity = np.real(1j * w * q[:, None] * phase)
    acceleration = np.real(-w * w * q[:, None] * phase)
    return float(np.mean(np.sum(velocity * (a @ acceleration + b @ velocity), axis=0)))


def test_the_speed_terms_radiate_the_power_of_the_relative_vertical_motion():
    """A physical check: at speed U a section at x sees the vertical velocity z' - x theta' + U theta,
    i.e. a heave z - i (U / w) theta; STF's coefficients at speed take from any harmonic heave-pitch
    motion exactly the power that the zero-speed ones take from that relative motion, so never less than
    zero (their antisymmetric parts - U A33 in B35 and B53, U B33 / w^2 in A35 and A53 - and the
    (U / w)^2 terms of pitch together; any one wrong breaks it). The zero-speed coefficients of the
    bundled table at 1.6 rad/s, made reciprocal."""
    from shiproll.studies.hydrodynamics import precomputed_trawler, radiation_table

    table = radiation_table(precomputed_trawler())
    w, u = 1.6, 4.3
    a0, b0 = table.at(w)
    # the identity holds for reciprocal zero-speed coefficients (a35 = a53, b35 = b53; the table's own
    # reciprocity error, up to 2 %, would radiate a little power of its own)
    a0, b0 = 0.5 * (a0 + a0.T), 0.5 * (b0 + b0.T)
    a, b = salvesen_tuck_faltinsen(a0, b0, u, w)
    for _ in range(20):
        q = RNG.normal(size=3) + 1j * RNG.normal(size=3)
        q[1] = 0.0  # heave and pitch (STF gives roll no speed terms)
        relative = q.copy()
        relative[0] = q[0] - 1j * u / w * q[2]
        at_speed = _mean_power(a, b, q, w)
        assert at_speed == pytest.approx(_mean_power(a0, b0, relative, w), rel=1e-9)
        assert at_speed > 0
    # a pitch alone at speed radiates more than at rest: the section's U theta adds to its velocity
    pitch = np.array([0, 0, 1.0 + 0j])
    assert _mean_power(a, b, pitch, w) > _mean_power(a0, b0, pitch, w)


@pytest.mark.parametrize("direction", [-1.0, 1.0])
def test_the_pitch_diffraction_term_is_minus_u_times_the_time_integral_of_the_heave_force(direction):
    """STF's pitch diffraction moment at speed, F5 - (U / i w_e) F3 with their exp(i w_e t), is in the time
    domain f5(t) - U int f3 dt: checked on sampled time series, the integral by the trapezoid rule
    (its mean removed: a periodic force has a periodic integral), in head (-1) and following (+1) seas,
    whose phase chi = direction w_e t + chi_0 runs the opposite ways."""
    force = np.array([3.0e4 - 2.0e4j, 5e2 + 1e2j, -7.0e4 + 1.5e4j])
    u, w, amplitude, chi0 = 4.3, 1.4, 0.5, 0.7
    at_speed = diffraction_at_speed(force, u, w, direction)
    t = np.linspace(0.0, 2 * math.pi / w, 4001)
    chi = direction * w * t + chi0
    f3 = np.real(amplitude * force[0] * np.exp(1j * chi))
    integral = np.concatenate([[0.0], np.cumsum(0.5 * (f3[1:] + f3[:-1]) * np.diff(t))])
    integral -= np.trapezoid(integral, t) / t[-1]
    expected = np.real(amplitude * force[2] * np.exp(1j * chi)) - u * integral
    np.testing.assert_allclose(np.real(amplitude * at_speed[2] * np.exp(1j * chi)), expected,
                               atol=1e-6 * abs(amplitude * force[2]))
    assert at_speed[0] == force[0] and at_speed[1] == force[1]


@pytest.fixture(scope="module")
def bare():
    """The default ship without its tank, resolved once (the third-order restoring: the linear
    heave-pitch solve takes its linear terms)."""
    return resolve_model(without_tank(load_model_file(preset_path("trawler", COUPLED))))


def test_the_model_takes_the_speed_terms_by_default_and_the_switch_removes_them(bare):
    """Default radiation: STF at Fn 0.3 (the model's rows hold the speed terms at each w_e: their
    antisymmetric parts -2 U B33 / w_e^2 and 2 U A33 from the table's zero-speed values); at Fn 0 and
    with radiation = 'zero-speed' the rows are the table's at w_e (and the diffraction the table's at w)."""
    assert bare.radiation_mode == "salvesen-tuck-faltinsen"
    ratios = np.array([1.8, 2.4])
    speed = 0.3 * math.sqrt(GRAVITY * bare.length)
    stf = parameter_columns(bare, ratios, np.full(2, 0.1), 0.3, math.pi)
    off = parameter_columns(replace(bare, radiation_mode="zero-speed"), ratios, np.full(2, 0.1), 0.3, math.pi)
    still = parameter_columns(bare, ratios, np.full(2, 0.1), 0.0, math.pi)
    for i, we in enumerate(stf[kernel.P_OMEGA]):
        a0, b0 = bare.radiation.at(we)
        assert off[kernel.P_M35, i] == a0[0, 2] and off[kernel.P_B53, i] == b0[2, 0]
        assert off[kernel.P_M55, i] == bare.pitch_inertia + a0[2, 2]
        assert stf[kernel.P_M35, i] - stf[kernel.P_M53, i] == pytest.approx(
            a0[0, 2] - a0[2, 0] - 2 * speed * b0[0, 0] / we**2, rel=1e-12)
        assert stf[kernel.P_B35, i] - stf[kernel.P_B53, i] == pytest.approx(
            b0[0, 2] - b0[2, 0] + 2 * speed * a0[0, 0], rel=1e-12)
        assert stf[kernel.P_M33, i] == off[kernel.P_M33, i] and stf[kernel.P_B33, i] == off[kernel.P_B33, i]
        assert stf[kernel.P_D3C, i] == off[kernel.P_D3C, i] and stf[kernel.P_D5C, i] != off[kernel.P_D5C, i]
        w = float(np.sqrt(GRAVITY * stf[kernel.P_WAVENUMBER, i]))  # w -> k -> w: equal to rounding, not bits
        force = bare.radiation.diffraction_at(w, math.pi)
        assert off[kernel.P_D5C, i] == pytest.approx(force[2].real, rel=1e-12)
        assert off[kernel.P_D5S, i] == pytest.approx(-force[2].imag, rel=1e-12)
    rows = slice(kernel.P_M33, kernel.P_D5S + 1)
    np.testing.assert_array_equal(still[rows], parameter_columns(replace(bare, radiation_mode="zero-speed"), ratios,
                                                                 np.full(2, 0.1), 0.0, math.pi)[rows])


def _linear_response(model, ratios, froude_number):
    """Heave / A and pitch / (k A) of the linear heave-pitch response in head seas."""
    amplitude = 0.05
    p = parameter_columns(model, ratios, np.full(ratios.size, amplitude), froude_number, math.pi)
    y = linear_heave_pitch(p, exact_linear_terms(model, p) if model.restoring_mode == "exact" else None)
    we, k = p[kernel.P_OMEGA], p[kernel.P_WAVENUMBER]
    return np.hypot(y[0], y[4] / we) / amplitude, np.hypot(y[2], y[6] / we) / (k * amplitude)


def test_at_fn_03_the_speed_terms_lower_the_pitch_peak_and_move_the_resonances_up(bare):
    """The review's finding, on today's wave forces: at Fn 0.3 in head seas the zero-speed radiation puts
    the pitch peak at w_e / w4 of about 1.85 (2.2 per kA; Smith's decay now in the Froude-Krylov force),
    the STF terms (more pitch damping, (U / w_e)^2 B33, and the speed coupling) lower it by about a tenth and
    move the heave and pitch resonances up to 2.2-2.35 w4; and at Fn 0 the switch changes nothing."""
    ratios = np.linspace(1.5, 3.0, 61)
    zero = replace(bare, radiation_mode="zero-speed")
    heave0, pitch0 = _linear_response(zero, ratios, 0.3)
    heave, pitch = _linear_response(bare, ratios, 0.3)
    assert ratios[np.argmax(pitch0)] < 2.0 and 2.2 <= ratios[np.argmax(pitch)] <= 2.35
    assert 2.2 <= ratios[np.argmax(heave)] <= 2.35
    assert pitch.max() < 0.95 * pitch0.max()
    near = ratios <= 2.0  # the tongue of parametric roll at twice w4
    assert np.all(pitch[near] < pitch0[near])
    for a, b in zip(_linear_response(zero, ratios, 0.0), _linear_response(bare, ratios, 0.0)):
        np.testing.assert_array_equal(a, b)


def test_the_radiation_switch_on_the_command_line_and_in_the_model_file(capsys, tmp_path):
    """--radiation reaches simulate (its result records which), a model file's [model] radiation too; bad
    values are one-line errors naming the flag or the key."""
    for choice in ("salvesen-tuck-faltinsen", "zero-speed"):
        out = tmp_path / f"{choice}.nc"
        code, _, err = run(capsys, "simulate", "--preset", "trawler", "--tank", "none", "--radiation", choice,
                           "--initial-heel-deg", "0", "--duration", "20", "--out", out, "--json")
        assert code == 0, err
        with xr.open_dataset(out, engine="h5netcdf") as ds:
            assert json.loads(ds.attrs["inputs"])["radiation"] == choice
    one_line_error(*run(capsys, "map", "--preset", "trawler", "--radiation", "strip"), "--radiation", "'strip'")
    from shiproll.interfaces.cli import main

    assert main(["presets", "export", "trawler", str(tmp_path), "--kind", "coupled model"]) == 0
    capsys.readouterr()
    path = tmp_path / "trawler_model.toml"
    text = path.read_text()
    assert "[model]\n" in text
    path.write_text(text.replace("[model]\n", '[model]\nradiation = "zero-speed"\n', 1))
    assert load_model_file(path).radiation == "zero-speed"
    path.write_text(text.replace("[model]\n", '[model]\nradiation = "strip"\n', 1))
    one_line_error(*run(capsys, "simulate", path, "--duration", "10"), "[model]", "radiation", "zero-speed", "'strip'")
