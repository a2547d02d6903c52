"""One notation for the symbols that names and notes spell in plain text (``omega_4``, ``w4``,
``w_e / w4``, ``eta_t``, ...): as matplotlib mathtext in figures, as HTML in the report.

Datasets, file notes and preset names spell symbols in ASCII (they travel through NetCDF, CSV and
terminals); a figure title or a report sentence shows them as the symbols they are, the same way
everywhere. Only whole tokens are replaced (``w4`` but not ``w40``; ``mu`` but not ``maximum``), and
never inside a ``$...$`` already written as mathtext.
"""

import re

# (pattern, mathtext, html; "{}" the pattern's group): ratios first, so that "w_e / w4" becomes one
# symbol, not two
_SYMBOLS = (
    (r"(?:omega_([et])|w_([et]))\s*/\s*(?:omega_4|w4)", r"\omega_{}/\omega_4", "ω<sub>{}</sub>/ω<sub>4</sub>"),
    (r"omega_([0-9a-z]{1,2})", r"\omega_{{{}}}", "ω<sub>{}</sub>"),
    (r"w4", r"\omega_4", "ω<sub>4</sub>"),
    (r"w_([etn])", r"\omega_{}", "ω<sub>{}</sub>"),
    (r"eta_t", r"\eta_t", "η<sub>t</sub>"),
    (r"dGM", r"\delta GM", "δGM"),
    (r"A_w", r"A_w", "A<sub>w</sub>"),
    (r"xi_t", r"\xi_t", "ξ<sub>t</sub>"),
    (r"sigma\^2", r"\sigma^2", "σ<sup>2</sup>"),
    (r"omega", r"\omega", "ω"),
    (r"zeta", r"\zeta", "ζ"),
    (r"epsilon", r"\varepsilon", "ε"),
    (r"lambda", r"\lambda", "λ"),
    (r"mu", r"\mu", "μ"),
    (r"phi", r"\phi", "φ"),
    (r"tau", r"\tau", "τ"),
)
_PATTERN = re.compile("|".join(f"(?<![\\w\\\\])(?:{p})(?!\\w)" for p, _, _ in _SYMBOLS))
_ONE = [re.compile(f"^(?:{p})$") for p, _, _ in _SYMBOLS]


def _replace(text: str, form: int) -> str:
    def one(match):
        token = match.group(0)
        for pattern, symbols in zip(_ONE, _SYMBOLS):
            found = pattern.match(token)
            if found:
                symbol = symbols[form].format(*(g for g in found.groups() if g is not None))
                return f"${symbol}$" if form == 1 else symbol
        return token

    return _PATTERN.sub(one, text)


def mathtext(text: str) -> str:
    """``text`` with its plain-text symbols as mathtext (``omega_4`` -> ``$\\omega_4$``), the parts
    already between ``$`` left alone."""
    pieces = str(text).split("$")
    return "$".join(piece if i % 2 else _replace(piece, 1) for i, piece in enumerate(pieces))


def html_symbols(escaped: str) -> str:
    """Already HTML-escaped ``escaped`` with its plain-text symbols as HTML (``w4`` -> ``ω<sub>4</sub>``)."""
    return _replace(escaped, 2)


__all__ = ["html_symbols", "mathtext"]
