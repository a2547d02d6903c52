"""Regular waves and the encounter frequency (seed 002 section 2.1)."""

import math
from dataclasses import dataclass

import numpy as np

from shiproll.descriptions._checks import number

GRAVITY = 9.80665  # [m/s^2]


def encounter_frequency(wave_frequency, speed, heading):
    """Encounter frequency seen by a ship with forward speed.

    Parameters
    ----------
    wave_frequency : float or array
        Absolute wave frequency omega [rad/s].
    speed : float or array
        Ship speed U [m/s].
    heading : float or array
        Wave heading chi [rad]; chi = pi is head seas, 0 following seas, pi/2 beam seas.

    Returns
    -------
    float or array
        omega_e = omega - omega^2 U cos(chi) / g [rad/s], deep water (k = omega^2/g).

    Notes
    -----
    Seed 002 section 2.1 (the unnumbered equation after eq. 3). In following seas omega_e can be
    negative; its magnitude is the observed frequency.
    """
    return wave_frequency - wave_frequency**2 * speed * np.cos(heading) / GRAVITY


@dataclass(frozen=True)
class RegularWave:
    """A regular deep-water wave met by a ship at a given speed and heading.

    Parameters
    ----------
    frequency : float
        Absolute wave frequency omega [rad/s] (> 0).
    amplitude : float
        Wave amplitude A_w [m] (>= 0).
    heading : float
        Wave heading chi [rad]; pi = head seas (seed 000 convention), pi/2 = beam seas.
    speed : float
        Ship speed U [m/s] (>= 0).
    """

    frequency: float
    amplitude: float = 0.0
    heading: float = math.pi
    speed: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "frequency", number(self.frequency, "frequency", "RegularWave", gt=0))
        object.__setattr__(self, "amplitude", number(self.amplitude, "amplitude", "RegularWave", ge=0))
        object.__setattr__(self, "heading", number(self.heading, "heading", "RegularWave"))
        object.__setattr__(self, "speed", number(self.speed, "speed", "RegularWave", ge=0))

    @property
    def wavenumber(self) -> float:
        """k = omega^2 / g [rad/m] (deep water)."""
        return self.frequency**2 / GRAVITY

    @property
    def length(self) -> float:
        """Wave length 2 pi / k [m]."""
        return 2 * math.pi / self.wavenumber

    @property
    def slope_amplitude(self) -> float:
        """Maximum wave slope k A_w [rad]."""
        return self.wavenumber * self.amplitude

    @property
    def encounter_frequency(self) -> float:
        """omega_e [rad/s], seed 002 section 2.1."""
        return float(encounter_frequency(self.frequency, self.speed, self.heading))
