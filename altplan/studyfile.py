"""Reading a study or robot file, and its errors as one line naming the field
(``field.path: what is wrong; the fix``): :class:`StudyError` and pydantic's errors reworded.
"""

from __future__ import annotations

import re
from pathlib import Path

import yaml
from pydantic import ValidationError


class StudyError(ValueError):
    """A bad study file; ``str()`` is one line naming the field."""


def _format_loc(loc) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif part in ("screw_table", "urdf", "RobotRef", "tuple[float, float, float]",
                      "Inertia") or str(part).startswith(("tagged-union", "tuple[", "tag:")):
            continue  # union branch tags add no information
        else:
            out += ("." if out else "") + str(part)
    return out


_FIELD_PATH = re.compile(r"[A-Za-z_]\w*(\[\d+\])*(\.[A-Za-z_]\w*(\[\d+\])*)*")


def _short(value, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def one_line(err: ValidationError, where=lambda loc: loc) -> str:
    """The first error as ``field.path: message``; ``where`` may rewrite the path."""
    e = err.errors()[0]
    loc = _format_loc(e["loc"])
    msg = e["msg"].removeprefix("Value error, ")
    head, _, rest = msg.partition(": ")
    if rest and _FIELD_PATH.fullmatch(head):
        # our validators name the sub-field themselves: "start_deg: ..." -> joints[0].start_deg
        loc, msg = (f"{loc}.{head}" if loc else head), rest
    if e["type"] == "missing":
        msg = "required field is missing; add it"
    elif e["type"] == "extra_forbidden":
        msg = "unknown field; remove it or check its spelling"
    elif e["type"] in ("union_tag_not_found", "union_tag_invalid"):
        loc, msg = f"{loc}.source", "must be 'screw_table' or 'urdf'"
    elif "input" in e and e["type"] != "value_error":
        msg = f"{msg} (got {_short(e['input'])})"
    loc = where(loc)
    return f"{loc}: {msg}" if loc else msg


def read_text(path: Path, what: str) -> str:
    if not path.is_file():
        raise StudyError(f"{what}: file {str(path)!r} does not exist")
    try:
        return path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise StudyError(f"{what}: {str(path)!r} cannot be read ({type(exc).__name__})") from None


def read_yaml(path: Path, what: str) -> dict:
    text = read_text(path, what)
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}" if mark else ""
        raise StudyError(f"{what}: {str(path)!r} is not valid YAML{at}") from None
    if not isinstance(data, dict):
        raise StudyError(f"{what}: {str(path)!r} must be a YAML mapping of fields")
    return data
