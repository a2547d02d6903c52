"""Text output for the terminal (without ``--json``): a readable table of names, values to four
significant figures and units, true/false for flags, "none" where the JSON says null."""

import math

import numpy as np

# units of common summary names when the caller has none from a Dataset
_SUFFIX_UNITS = (("_deg", "deg"), ("_frequency", "rad/s"), ("_period", "s"), ("_time", "s"), ("_kn", "kn"),
                 ("_kpa", "kPa"), ("_kw", "kW"), ("_kwh", "kW h"))
_NAME_UNITS = {"frequency": "rad/s", "frequencies": "rad/s", "speed": "m/s", "wave_length": "m", "wave_amplitude": "m",
               "gm": "m", "gz": "m", "max_gz": "m", "gm_calm": "m", "gm_mean": "m", "gm_max": "m", "gm_min": "m",
               "mean_gm_shift": "m", "delta_gm": "m", "delta_gm_half_range": "m", "crest_x": "m",
               "angle_of_vanishing_stability": "deg", "heel_at_max_gz": "deg", "h_critical": "1", "duration": "s",
               "final_time": "s", "peak_roll_reduction": "%", "best_peak_roll_reduction": "%",
               "peak_moment_ratio": "N m/rad", "capsize_time": "s", "heave_amplitude": "m", "tank_fluid_mass": "kg",
               "unstable_area": "m", "pump_flow_max": "m3/s"}
LIST_SHOWN = 6  # a longer list is shown by its first values and its length


def _unit(name: str, units: dict) -> str:
    if name in units:
        return units[name]
    if name in _NAME_UNITS:
        return _NAME_UNITS[name]
    for suffix, unit in _SUFFIX_UNITS:
        if name.endswith(suffix):
            return unit
    return ""


def format_value(value) -> str:
    """One value as text: 4 significant figures, true/false, none for missing."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, np.generic):
        value = value.item()
    if value is None:
        return "none"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return "none"
        if value == int(value) and abs(value) < 1e6:
            return str(int(value))
        return f"{value:.4g}"
    if isinstance(value, (list, tuple)):
        shown = ", ".join(format_value(v) for v in value[:LIST_SHOWN])
        more = f", ... ({len(value)} values)" if len(value) > LIST_SHOWN else ""
        return f"[{shown}{more}]"
    return str(value)


def text_lines(summary: dict, units: dict | None = None, indent: str = "") -> list[str]:
    """The summary as aligned lines ``name  value unit``; nested dicts indented under their name.

    ``units`` maps names to units; a dict under a nested summary's name gives the units inside it
    (``"1"`` for none).
    """
    units = units or {}
    width = max((len(str(k)) for k in summary), default=0)
    lines = []
    for key, value in summary.items():
        key = str(key)
        if isinstance(value, dict):
            lines.append(f"{indent}{key}:")
            inner = units.get(key)
            lines += text_lines(value, inner if isinstance(inner, dict) else units, indent + "  ")
            continue
        if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            for i, item in enumerate(value):
                lines.append(f"{indent}{key} [{i}]:")
                lines += text_lines(item, units, indent + "  ")
            continue
        unit = _unit(key, units)
        text = format_value(value)
        unit = "" if unit in ("", "1") or text in ("none", "true", "false") else f" {unit}"
        lines.append(f"{indent}{key:<{width}}  {text}{unit}")
    return lines
