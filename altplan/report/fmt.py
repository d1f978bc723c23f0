"""Report part: number formatting (thin spaces, rounding up durations, dashes for gaps)."""

from __future__ import annotations

import math
from typing import Any






RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)
NNBSP = "\u202f"  # narrow no-break space: thousands separator
NBSP = "\u00a0"   # between a number and its unit
DASH = "\u2014"


def _bad(x: Any) -> bool:
    return x is None or (isinstance(x, float) and not math.isfinite(x))


def fmt_sci(x: Any) -> str:
    """4 significant digits, scientific: ``4.520e-02``."""
    return DASH if _bad(x) else f"{float(x):.3e}"


def _group(int_digits: str) -> str:
    """'1234567' -> '1 234 567' (narrow no-break spaces); 4-digit numbers stay ungrouped."""
    if len(int_digits) <= 4:
        return int_digits
    head = len(int_digits) % 3 or 3
    parts = [int_digits[:head]] + [int_digits[i:i + 3] for i in range(head, len(int_digits), 3)]
    return NNBSP.join(parts)


def fmt_fixed(x: Any, decimals: int = 1, *, ceil: bool = False) -> str:
    """Fixed point with grouped thousands; ``ceil`` rounds up (durations never stop short)."""
    if _bad(x):
        return DASH
    v = float(x)
    if ceil:
        scale = 10.0 ** decimals
        v = math.ceil(v * scale - 1e-9 * max(1.0, abs(v * scale))) / scale
    s = f"{abs(v):.{decimals}f}"
    ip, _, fp = s.partition(".")
    out = _group(ip) + ("." + fp if fp else "")
    return ("\u2212" if v < 0 and float(s) != 0 else "") + out


def fmt_int(x: Any) -> str:
    return DASH if _bad(x) else fmt_fixed(math.ceil(float(x) - 1e-9), 0)


def fmt_hours(x: Any) -> str:
    """Test durations in hours: 0.1 h, rounded up."""
    return fmt_fixed(x, 1, ceil=True)


def fmt_days(x: Any) -> str:
    return fmt_fixed(x, 1, ceil=True)


def fmt_pct(frac: Any, decimals: int = 2) -> str:
    """A fraction as percent: 0.0004 -> '0.04 %'."""
    return DASH if _bad(frac) else fmt_fixed(100.0 * float(frac), decimals) + NBSP + "%"


def fmt_g(x: Any, sig: int = 4) -> str:
    """Input values: up to ``sig`` significant digits, no trailing zeros."""
    if _bad(x):
        return DASH
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, (int, float)):
        v = float(x)
        if v == int(v) and abs(v) < 1e7:
            return fmt_fixed(v, 0)
        s = f"{v:.{sig}g}"
        return s.replace("-", "\u2212") if "e" not in s else s
    return str(x)


def fmt_tf(x: Any) -> str:
    """Cycle time: at least one decimal, ``2.0``, ``2.25``."""
    if _bad(x):
        return DASH
    s = f"{float(x):.3f}".rstrip("0")
    return s + "0" if s.endswith(".") else s


def _b_label(p: float) -> str:
    v = 100.0 * float(p)
    return f"B{v:.0f}" if abs(v - round(v)) < 1e-9 else f"B{v:g}"


_NUMBER_WORDS = ["zero", "one", "two", "three", "four", "five", "six", "seven", "eight",
                 "nine", "ten", "eleven", "twelve"]


def _count_word(n: int) -> str:
    return _NUMBER_WORDS[n] if 0 <= n < len(_NUMBER_WORDS) else str(n)


# ------------------------------------------------------------------------------ loading


def wrap_name(name: Any) -> str:
    """A joint name that may wrap after its underscores (long URDF names in narrow columns)."""
    return str(name).replace("_", "_\u200b")
