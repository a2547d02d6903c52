"""JSON summaries for ``--json``: plain types, NaN and inf as null (light imports: CLI start-up)."""

import json
import math

import numpy as np


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        value = float(value)
        return value if math.isfinite(value) else None
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def to_json(summary: dict) -> str:
    """JSON text of a summary; NaN and inf become null."""
    return json.dumps(_jsonable(summary), indent=2, allow_nan=False)
