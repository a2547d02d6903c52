"""Compiled kernels of the restoring: the exact hydrostatic restoring of a hull in a wave (one state,
callable from other compiled code, and a batch parallel over states), the same from the hull's
section table (the general lookup and the upright one, with the roll stiffness; docs/theory.md
section 10.3, "The tabulation") and the third-order polynomial of ``shiproll.descriptions.restoring``
at one state.

Plain float64/int64 arrays only. The references they are tested against: the exact restoring of
``shiproll.models.restoring.HydrostaticRestoring.forces`` and ``RestoringPolynomial.evaluate``.

Signs (those of ``shiproll.models.restoring``): Z up, K port side up, M bow down, on the ship;
heave z of G up, roll phi port up and pitch theta bow down, both about G; the water surface at
station x is draft - z - KG (1 - cos phi cos theta) + kappa(x) A cos(k (x - x_G) - chi) above the keel
point below G (docs/theory.md eqs. 10.3a, 10.3b), kappa the station's Smith factor
(``shiproll.models.restoring.froude_krylov_decay``, computed outside the kernel once per wave).

Hull geometry arguments (those of ``shiproll.models.hydrostatics.HullGeometry``): ``py``, ``pz``
the concatenated section polygons (section s is ``py[starts[s] : starts[s] + counts[s]]``) and
``x`` the stations [m]; ``draft`` [m] at G, ``centre_of_gravity`` (x_G, y_G, z_G) [m], ``weight``
[N] and ``density`` [kg/m^3] of the floating hull.
"""

import math

import numpy as np
from numba import njit, prange

from shiproll.descriptions.constants import GRAVITY
from shiproll.models._hull_kernel import section_below, section_below_with_chord


@njit(cache=True)
def exact_restoring(py, pz, starts, counts, x, draft, centre_of_gravity, weight, density, wave_number, amplitude,
                    decay, z, phi, theta, chi, out):
    """Exact hydrostatic Z [N], K [N m], M [N m] of the hull at one state, written into ``out`` (3,).

    The wetted hull below the effective wave surface (hydrostatic pressure below the incident
    elevation times ``decay`` (stations,), Smith's kappa(x): the Froude-Krylov force with the
    pressure's decay with depth; ones: a long wave) by sections: each section is clipped by the water
    line y sin(phi) + z cos(phi) = level / cos(theta) + (x - x_G) tan(theta) of its station, level the
    surface's height above the keel point below G (the hull turned about G), and the volume and its
    moments are integrated over the stations by the trapezoid rule, as in ``HullGeometry.immersion``;
    then Z = rho g V - W, K = rho g V (B - G) . (0, cos phi, -sin phi),
    M = -rho g V (B - G) . (cos theta, sin theta sin phi, sin theta cos phi).
    """
    n_sec = starts.shape[0]
    largest = 0
    for k in range(n_sec):
        largest = max(largest, counts[k])
    buf_y = np.empty(2 * largest + 4)
    buf_z = np.empty(2 * largest + 4)
    buf_on = np.empty(2 * largest + 4, dtype=np.bool_)
    s, c = math.sin(phi), math.cos(phi)
    cos_t, tan_t = math.cos(theta), math.tan(theta)
    x_g = centre_of_gravity[0]
    # the calm surface above the keel point below G, the hull turned about G (docs/theory.md eq. 10.3a)
    keel_level = draft - z - centre_of_gravity[2] * (1.0 - c * cos_t)
    volume = 0.0
    moment_x = 0.0
    moment_y = 0.0
    moment_z = 0.0
    for k in range(n_sec):
        level = keel_level
        if amplitude != 0.0:
            level += decay[k] * amplitude * math.cos(wave_number * (x[k] - x_g) - chi)
        area, first_y, first_z = section_below(py, pz, starts[k], counts[k], level / cos_t + (x[k] - x_g) * tan_t,
                                                s, c, buf_y, buf_z, buf_on)
        # trapezoid weight of station k (half of each neighbouring interval)
        w = 0.5 * ((x[k + 1] if k + 1 < n_sec else x[k]) - (x[k - 1] if k > 0 else x[k]))
        volume += w * area
        moment_x += w * area * x[k]
        moment_y += w * first_y
        moment_z += w * first_z
    rho_g = density * GRAVITY
    # rho g V (B - G) from the moments of volume
    lever_x = rho_g * (moment_x - volume * centre_of_gravity[0])
    lever_y = rho_g * (moment_y - volume * centre_of_gravity[1])
    lever_z = rho_g * (moment_z - volume * centre_of_gravity[2])
    out[0] = rho_g * volume - weight
    out[1] = lever_y * c - lever_z * s
    out[2] = -(lever_x * cos_t + math.sin(theta) * (lever_y * s + lever_z * c))


@njit(cache=True, nogil=True)
def exact_restoring_batch(py, pz, starts, counts, x, draft, centre_of_gravity, weight, density, wave_number, decay,
                          states, out):
    """:func:`exact_restoring` at many states of one wave (``decay`` its Smith factors): ``states`` (n, 5)
    rows (z, phi, theta, A, chi), ``out`` (n, 3) rows (Z, K, M). Threads run it on blocks of rows
    (``shiproll.threads``)."""
    for n in range(states.shape[0]):
        exact_restoring(py, pz, starts, counts, x, draft, centre_of_gravity, weight, density, wave_number,
                        states[n, 3], decay, states[n, 0], states[n, 1], states[n, 2], states[n, 4], out[n])


@njit(cache=True)
def _power(value, n):
    if n == 0:
        return 1.0
    if n == 1:
        return value
    if n == 2:
        return value * value
    return value * value * value if n == 3 else value**n


@njit(cache=True)
def evaluate_restoring(exponents, harmonic, coefficients, z, phi, theta, amplitude, chi, out3):
    """Z, K, M of the third-order polynomial (``RestoringPolynomial``'s table) at one state, into ``out3``.

    exponents : int64 (n, 4) powers of (z, phi, theta, A); harmonic : int64 (n,) 0 constant, +m
    cos(m chi), -m sin(m chi), m <= 3; coefficients : float64 (3, n).
    """
    c1, s1 = math.cos(chi), math.sin(chi)
    c2, s2 = c1 * c1 - s1 * s1, 2.0 * s1 * c1
    c3, s3 = c1 * c2 - s1 * s2, s1 * c2 + c1 * s2
    out3[0] = 0.0
    out3[1] = 0.0
    out3[2] = 0.0
    for n in range(exponents.shape[0]):
        h = harmonic[n]
        if h == 0:
            wave = 1.0
        elif h == 1:
            wave = c1
        elif h == -1:
            wave = s1
        elif h == 2:
            wave = c2
        elif h == -2:
            wave = s2
        elif h == 3:
            wave = c3
        else:
            wave = s3
        basis = (_power(z, exponents[n, 0]) * _power(phi, exponents[n, 1]) * _power(theta, exponents[n, 2])
                 * _power(amplitude, exponents[n, 3]) * wave)
        out3[0] += coefficients[0, n] * basis
        out3[1] += coefficients[1, n] * basis
        out3[2] += coefficients[2, n] * basis


# --- the tabulated exact restoring (docs/theory.md section 10.3, "The tabulation") ---------------
#
# In head and following seas the water surface is level across each section, so the section's
# immersed area A and first moments (A y, A z in section axes) are functions of its waterline height
# h (y sin phi + z cos phi <= h) and the heel phi alone. Table layout: ``table[j, s, i, v]`` for heel
# interval j (between the heel nodes phi_j = j * heel_step and phi_j+1 on [0, pi]), station s, level
# node i (h_i = level_low[j, s] + i * level_step[j, s], from the section's lowest to its highest point
# at either heel of the interval: every node cuts the section at one heel at least) and the twelve
# values v: at heel node j, A, A y, A z (0-2) and their exact derivatives in h (3-5), the waterline
# chord c, c y_c, c z_c (the boundary moves along its normal at unit speed as h grows); then the same
# six at heel node j + 1 less those at node j (6-11). One level grid for both heels of an interval:
# a lookup reads one record pair (levels i and i + 1, 192 contiguous bytes) and computes one set of
# Hermite weights, the heel blend applied to the values before the level interpolation.
N_TABLE_VALUES = 12
N_NODE_VALUES = 6  # A, A y, A z and their level derivatives, at one heel node
# the fast-math flags of the coupled kernel (``shiproll.models.coupled.FAST``: multiply-adds fused,
# reciprocals; no "reassoc", so that the bits do not depend on where the code was compiled)
FAST = {"contract", "arcp", "nsz"}
# offsets into a record pair as unsigned integers: a signed index costs a test for a negative
# (wrap-around) index per load
_OFFSETS = tuple(np.uint64(v) for v in range(2 * N_TABLE_VALUES))


@njit(cache=True, parallel=True)
def build_section_table(py, pz, starts, counts, level_low, level_step, heel_step, table):
    """Fill ``table`` (heel intervals, stations, levels, 12) by clipping every section at both heel nodes
    of every interval at each of the interval's levels (above); ``level_low``, ``level_step`` (heel
    intervals, stations). Upright and capsized (heel nodes 0 and pi) a symmetric section's A y and its
    derivative are set to exactly zero, not the clipping's rounding, so that an upright ship stays
    exactly upright."""
    n_interval, n_sec, n_level = table.shape[0], table.shape[1], table.shape[2]
    largest = 0
    for k in range(n_sec):
        largest = max(largest, counts[k])
    for j in prange(n_interval):
        buf_y = np.empty(2 * largest + 4)
        buf_z = np.empty(2 * largest + 4)
        buf_on = np.empty(2 * largest + 4, dtype=np.bool_)
        s0, c0 = math.sin(j * heel_step), math.cos(j * heel_step)
        s1, c1 = math.sin((j + 1) * heel_step), math.cos((j + 1) * heel_step)
        for k in range(n_sec):
            for i in range(n_level):
                level = level_low[j, k] + i * level_step[j, k]
                here = section_below_with_chord(py, pz, starts[k], counts[k], level, s0, c0, buf_y, buf_z, buf_on)
                there = section_below_with_chord(py, pz, starts[k], counts[k], level, s1, c1, buf_y, buf_z, buf_on)
                for v in range(N_NODE_VALUES):
                    a, b = here[v], there[v]
                    if v == 1 or v == 4:  # A y and its derivative: zero on the symmetry heels
                        if j == 0:
                            a = 0.0
                        if j == n_interval - 1:
                            b = 0.0
                    table[j, k, i, v] = a
                    table[j, k, i, N_NODE_VALUES + v] = b - a


@njit(cache=True, inline="always", error_model="numpy", fastmath=FAST)
def heel_nodes(phi, heel_step, n_interval):
    """(interval j, fraction in [0, 1], sign of A y) of a heel ``phi`` [rad] between the table's heel
    nodes j and j + 1 on [0, pi]: |phi| folded into [0, pi] (a heel past pi to one side is one below
    pi to the other; the sections are symmetric, so A and A z are even in the heel and A y odd)."""
    mirror = 1.0 if phi >= 0.0 else -1.0
    a = abs(phi)
    if a > 2.0 * math.pi:
        a -= 2.0 * math.pi * math.floor(a / (2.0 * math.pi))
    if a > math.pi:
        a = 2.0 * math.pi - a
        mirror = -mirror
    u = a / heel_step
    j = min(int(u), n_interval - 1)
    return j, u - j, mirror


@njit(cache=True, inline="always", error_model="numpy", fastmath=FAST)
def _find_records(level_low, inverse_level_step, x, x_g, keel_level, wave_cos, wave_sin, wave_c, wave_s, tan_t,
                  n_level, first, per_station, record, offsets, fractions):
    """Each station's record pair (its offset into the flattened table: ``first`` + station *
    ``per_station`` + level node * ``record``) and its fraction of the level interval, into ``offsets``
    and ``fractions``: the waterline height level / cos(theta) + (x - x_G) tan(theta) with the wave
    (``keel_level``, ``wave_c``, ``wave_s`` already divided by cos(theta)) on the stations' level grid
    (``level_low``, ``inverse_level_step`` per station), clamped into the table: its lowest node is the
    dry section (nothing below the lowest vertex) and its highest the full one, each exactly, with
    t = 0 or 1."""
    top = n_level - 1.0
    for k in range(x.shape[0]):
        level = keel_level + wave_cos[k] * wave_c + wave_sin[k] * wave_s + (x[k] - x_g) * tan_t
        u = min(max((level - level_low[k]) * inverse_level_step[k], 0.0), top)
        i = min(int(u), n_level - 2)
        fractions[k] = u - i
        offsets[k] = np.uint64(first + k * per_station + i * record)


@njit(cache=True, inline="always", error_model="numpy", fastmath=FAST)
def _hermite_weights(t, step):
    """The cubic Hermite basis at fraction ``t`` of a level interval ``step`` [m] long: the weights of the
    values at its ends (h00, h01) and of their level derivatives (h10, h11)."""
    t2 = t * t
    h01 = t2 * (3.0 - 2.0 * t)
    return 1.0 - h01, t * (t - 1.0) * (t - 1.0) * step, h01, t2 * (t - 1.0) * step


@njit(cache=True, inline="always", error_model="numpy", fastmath=FAST)
def tabulated_restoring(table, level_low, inverse_level_step, level_step, heel_step, x, weights, draft,
                        centre_of_gravity, weight, density, wave_cos, wave_sin, amplitude, z, phi, theta, cos_chi,
                        sin_chi, cos_phi, sin_phi, cos_theta, sin_theta, offsets, fractions):
    """Z [N], K [N m], M [N m] of the hull at one state from the section table (above): each station's
    A, A y, A z by cubic Hermite interpolation in its waterline height, of the values and level
    derivatives blended linearly between the two heel nodes around the heel. The water surface,
    stations, trapezoid ``weights`` and assembly are those of :func:`exact_restoring`; the wave at
    station s, kappa_s A cos(k (x_s - x_G) - chi) = A (wave_cos[s] cos chi + wave_sin[s] sin chi) with
    wave_cos = kappa cos(k (x - x_G)), wave_sin = kappa sin(k (x - x_G)) of the point's wave (angle
    addition: no cosine per station). ``offsets`` (uint64) and ``fractions`` (stations,) are scratch.
    A non-finite state gives NaN forces.

    Two loops over the stations: the first finds every station's record pair and its fraction of the
    level interval (arithmetic only, :func:`_find_records`), the second reads the records and sums
    (loads whose addresses are known, so that the processor overlaps the stations' memory accesses
    instead of waiting on each)."""
    if not (math.isfinite(z) and math.isfinite(phi) and math.isfinite(theta) and math.isfinite(amplitude)):
        return math.nan, math.nan, math.nan
    n_interval, n_sec, n_level = table.shape[0], table.shape[1], table.shape[2]
    flat = table.reshape(-1)  # offsets by hand: no array views in the loops over the stations
    j, g, mirror = heel_nodes(phi, heel_step, n_interval)
    inverse_cos = 1.0 / cos_theta
    # the calm surface above the keel point below G (eq. 10.3a) and the wave, divided by cos(theta)
    keel_level = (draft - z - centre_of_gravity[2] * (1.0 - cos_phi * cos_theta)) * inverse_cos
    per_station = n_level * N_TABLE_VALUES
    _find_records(level_low[j], inverse_level_step[j], x, centre_of_gravity[0], keel_level, wave_cos, wave_sin,
                  amplitude * cos_chi * inverse_cos, amplitude * sin_chi * inverse_cos, sin_theta * inverse_cos, n_level,
                  j * n_sec * per_station, per_station, N_TABLE_VALUES, offsets, fractions)
    o = _OFFSETS
    step = level_step[j]
    volume = moment_x = moment_y = moment_z = 0.0
    for k in range(n_sec):
        h00, h10, h01, h11 = _hermite_weights(fractions[k], step[k])
        b = offsets[k]
        # per value: at levels i (entries 0-5: values, level derivatives) and i + 1 (12-17), each blended
        # with its heel difference 6 entries on
        area = (h00 * (flat[b] + g * flat[b + o[6]]) + h10 * (flat[b + o[3]] + g * flat[b + o[9]])
                + h01 * (flat[b + o[12]] + g * flat[b + o[18]]) + h11 * (flat[b + o[15]] + g * flat[b + o[21]]))
        first_y = (h00 * (flat[b + o[1]] + g * flat[b + o[7]]) + h10 * (flat[b + o[4]] + g * flat[b + o[10]])
                   + h01 * (flat[b + o[13]] + g * flat[b + o[19]]) + h11 * (flat[b + o[16]] + g * flat[b + o[22]]))
        first_z = (h00 * (flat[b + o[2]] + g * flat[b + o[8]]) + h10 * (flat[b + o[5]] + g * flat[b + o[11]])
                   + h01 * (flat[b + o[14]] + g * flat[b + o[20]]) + h11 * (flat[b + o[17]] + g * flat[b + o[23]]))
        w = weights[k]
        volume += w * area
        moment_x += w * x[k] * area
        moment_y += w * first_y
        moment_z += w * first_z
    moment_y *= mirror
    rho_g = density * GRAVITY
    lever_x = rho_g * (moment_x - volume * centre_of_gravity[0])
    lever_y = rho_g * (moment_y - volume * centre_of_gravity[1])
    lever_z = rho_g * (moment_z - volume * centre_of_gravity[2])
    return (rho_g * volume - weight, lever_y * cos_phi - lever_z * sin_phi,
            -(lever_x * cos_theta + sin_theta * (lever_y * sin_phi + lever_z * cos_phi)))


# The upright table (TabulatedRestoring.upright): per station and level of the first heel interval's
# grid, A, A z and their level derivatives at heel 0 (A y is zero there), then the roll derivative of
# A y, d(A y)/dphi, and its level derivative: the table's blend over its first heel interval is linear,
# so its d(A y)/dphi at 0+ is the interval's A y difference over the heel step.
N_UPRIGHT_VALUES = 6


@njit(cache=True, inline="always", error_model="numpy", fastmath=FAST)
def upright_restoring(upright, level_low, inverse_level_step, level_step, heel_step, x, weights, draft,
                      centre_of_gravity, weight, density, wave_cos, wave_sin, amplitude, z, theta, cos_chi, sin_chi,
                      cos_theta, sin_theta, offsets, fractions):
    """Z [N], K [N m], M [N m] and dK/dphi [N m / rad] of the hull upright (phi = 0) from the upright
    table (above): the values of :func:`tabulated_restoring` at phi = 0 (the first heel interval's level
    grid, ``level_low`` etc. its rows), with a third of its reads, and the roll stiffness of the
    tabulated restoring there, dK/dphi = rho g d(M_y)/dphi - rho g (M_z - V z_G) (K = lever_y cos(phi) -
    lever_z sin(phi), the waterline's change with cos(phi) of second order; G on the centre plane, as
    ``floating_hull`` puts it). A non-finite state gives NaN."""
    if not (math.isfinite(z) and math.isfinite(theta) and math.isfinite(amplitude)):
        return math.nan, math.nan, math.nan, math.nan
    n_sec, n_level = upright.shape[0], upright.shape[1]
    flat = upright.reshape(-1)
    inverse_cos = 1.0 / cos_theta
    keel_level = (draft - z - centre_of_gravity[2] * (1.0 - cos_theta)) * inverse_cos
    _find_records(level_low, inverse_level_step, x, centre_of_gravity[0], keel_level, wave_cos, wave_sin,
                  amplitude * cos_chi * inverse_cos, amplitude * sin_chi * inverse_cos, sin_theta * inverse_cos, n_level,
                  0, n_level * N_UPRIGHT_VALUES, N_UPRIGHT_VALUES, offsets, fractions)
    o = _OFFSETS
    volume = moment_x = moment_z = slope_y = 0.0
    for k in range(n_sec):
        h00, h10, h01, h11 = _hermite_weights(fractions[k], level_step[k])
        b = offsets[k]
        # entries 0-5 at level i: A, A z, dA/dh, d(A z)/dh, d(A y)/dphi, its level derivative; 6-11 at i + 1
        area = h00 * flat[b] + h10 * flat[b + o[2]] + h01 * flat[b + o[6]] + h11 * flat[b + o[8]]
        first_z = h00 * flat[b + o[1]] + h10 * flat[b + o[3]] + h01 * flat[b + o[7]] + h11 * flat[b + o[9]]
        turning = h00 * flat[b + o[4]] + h10 * flat[b + o[5]] + h01 * flat[b + o[10]] + h11 * flat[b + o[11]]
        w = weights[k]
        volume += w * area
        moment_x += w * x[k] * area
        moment_z += w * first_z
        slope_y += w * turning
    rho_g = density * GRAVITY
    lever_x = rho_g * (moment_x - volume * centre_of_gravity[0])
    lever_y = -rho_g * volume * centre_of_gravity[1]
    lever_z = rho_g * (moment_z - volume * centre_of_gravity[2])
    return (rho_g * volume - weight, lever_y, -(lever_x * cos_theta + sin_theta * lever_z),
            rho_g * slope_y - lever_z)


@njit(cache=True, nogil=True, error_model="numpy", fastmath=FAST)
def tabulated_restoring_batch(table, level_low, inverse_level_step, level_step, heel_step, x, weights, draft,
                              centre_of_gravity, weight, density, wave_cos, wave_sin, states, out):
    """:func:`tabulated_restoring` at many states: ``states`` (n, 5) rows (z, phi, theta, A, chi), each on
    the wave of its rows of ``wave_cos``, ``wave_sin`` (n, stations); ``out`` (n, 3) rows (Z, K, M).
    Threads run it on blocks of rows (``shiproll.threads``)."""
    n_sec = x.shape[0]
    offsets = np.empty(n_sec, dtype=np.uint64)  # the lookups' scratch, reused row by row
    fractions = np.empty(n_sec)
    for n in range(states.shape[0]):
        z, phi, theta, amplitude, chi = states[n, 0], states[n, 1], states[n, 2], states[n, 3], states[n, 4]
        out[n, 0], out[n, 1], out[n, 2] = tabulated_restoring(
            table, level_low, inverse_level_step, level_step, heel_step, x, weights, draft, centre_of_gravity, weight,
            density, wave_cos[n], wave_sin[n], amplitude, z, phi, theta, math.cos(chi), math.sin(chi), math.cos(phi),
            math.sin(phi), math.cos(theta), math.sin(theta), offsets, fractions)
