"""Physical constants used throughout shiproll, in one place (SI)."""

GRAVITY = 9.80665  # standard gravity [m/s^2]
SEA_WATER_DENSITY = 1025.0  # [kg/m^3]
FRESH_WATER_DENSITY = 1000.0  # [kg/m^3]
KNOT = 1852.0 / 3600.0  # one knot [m/s]
