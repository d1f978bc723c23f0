"""``package://NAME/...`` URIs of vendor URDFs, resolved as ROS tools resolve them.

Where a package NAME is looked for, in this order: the robot's ``package_dirs: {NAME: folder}``
(relative to the file that names them), a ``package.xml`` whose ``<name>`` is NAME in
the folder of the file that names the URI or any folder above it (a URDF inside its own
package), each folder of ``ROS_PACKAGE_PATH`` (NAME itself, or any direct subfolder whose
``package.xml`` says NAME), ``share/NAME`` of each ``AMENT_PREFIX_PATH`` entry, and
``share/NAME`` of the ``cmeel.prefix`` that pip-installed ROS packages (``example-robot-data``)
put into this Python's site-packages.
"""

from __future__ import annotations

import os
import site
import sys
import xml.etree.ElementTree as ET
from functools import lru_cache
from pathlib import Path

PREFIX = "package://"


class PackageError(ValueError):
    """One line: the URI, where it was looked for, and the fix."""


@lru_cache(maxsize=256)
def package_name(folder: Path) -> str | None:
    manifest = folder / "package.xml"
    if not manifest.is_file():
        return None
    try:
        el = ET.parse(manifest).getroot().find("name")
    except (OSError, ET.ParseError):
        return None
    return None if el is None or el.text is None else el.text.strip()


def _candidates(name: str, base: Path):
    for folder in [base, *base.parents]:
        if package_name(folder) == name:
            yield folder
    for entry in filter(None, os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep)):
        root = Path(entry)
        yield root / name
        if root.is_dir():
            yield from (sub for sub in sorted(root.iterdir()) if package_name(sub) == name)
    for entry in filter(None, os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)):
        yield Path(entry) / "share" / name
    for sp in [*site.getsitepackages(), site.getusersitepackages(), *sys.path]:
        yield Path(sp) / "cmeel.prefix" / "share" / name


def package_dir(name: str, base: Path) -> Path | None:
    """The folder of package ``name`` as seen from a file in ``base``, or None."""
    for folder in _candidates(name, base):
        if folder.is_dir() and (folder / "package.xml").is_file():
            return folder.resolve()
    return None


def dirs_of(robot, base: Path) -> dict[str, Path]:
    """A robot's ``package_dirs`` as absolute folders (relative ones from ``base``, the folder
    of the file that names them; the study loader makes a robot file's absolute)."""
    return {k: (Path(base) / v).resolve() for k, v in (getattr(robot, "package_dirs", None)
                                                       or {}).items()}


def resolve(uri: str, base: Path, where: str, dirs: dict | None = None) -> Path:
    """The path of ``uri`` (``package://NAME/rest`` or a plain path relative to ``base``);
    ``dirs`` (``robot.package_dirs``, absolute) are looked in first."""
    if not uri.startswith(PREFIX):
        p = Path(uri)
        return p if p.is_absolute() else base / p
    name, _, rest = uri[len(PREFIX):].partition("/")
    if dirs and name in dirs:
        folder = Path(dirs[name])
        if not folder.is_dir():
            raise PackageError(f"robot.package_dirs.{name}: {str(folder)!r} is not a folder; "
                               "give the package's folder, relative to the file that names it")
        return folder / rest
    folder = package_dir(name, base)
    if folder is None:
        raise PackageError(f"{where}: package {name!r} of {uri!r} not found (looked above "
                           f"{base}, in ROS_PACKAGE_PATH, AMENT_PREFIX_PATH and pip's "
                           "cmeel.prefix); install it or give a path relative to the file")
    return folder / rest
