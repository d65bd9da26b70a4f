"""Reading URDF files the way PyBullet reads them: XML headers, ``package://`` URIs, data-set prefixes.

PyBullet's TinyXML parser ignores the XML declaration, and ``pybullet_data`` ships files that begin
with ``<?xml version="0.0" ?>``, which lxml (rightly) refuses as an unsupported XML version. Since
the version number does not change how these files parse, :func:`normalize_xml_declaration` rewrites
a declared version other than 1.0 to 1.0 before the strict parse; everything else in the file is
still checked strictly.

``package://NAME/rest`` URIs are found as ROS finds them, through the directories listed in
``ROS_PACKAGE_PATH`` (each directory is a package named after its folder or holds packages as
sub-folders); then in an installed Python distribution named ``NAME`` that carries the package's
share folder (``example-robot-data`` on PyPI installs ``<prefix>/share/example-robot-data/robots/...``,
the layout of a ROS install prefix, found through :mod:`importlib.metadata` wherever pip put it);
and, as PyBullet and the existing mesh resolution do, in the URDF's ancestor folders.
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path

#: The XML declaration's version attribute (lxml accepts only 1.x).
_DECLARED_VERSION = re.compile(rb"""^(\s*<\?xml[^>]*?\bversion\s*=\s*)(["'])([^"']*)\2""")

#: Prefix of a URDF reference inside PyBullet's own data set.
PYBULLET_DATA_PREFIX = "pybullet_data:"
#: Prefix of a ROS package URI.
PACKAGE_PREFIX = "package://"


def normalize_xml_declaration(data: bytes) -> bytes:
    """Rewrite an XML declaration whose version is not 1.x to version 1.0; other bytes unchanged."""
    m = _DECLARED_VERSION.match(data)
    if m is None or m.group(3).startswith(b"1."):
        return data
    return data[: m.start(3)] + b"1.0" + data[m.end(3):]


def ros_package_dirs(env: Mapping[str, str] | None = None) -> dict[str, str]:
    """``{package name: directory}`` for the packages found through ``ROS_PACKAGE_PATH``.

    Each listed directory counts as a package of its own folder name, and its sub-folders as packages
    of theirs (one level, as a workspace's ``src`` folder holds them); earlier entries win.
    """
    text = (os.environ if env is None else env).get("ROS_PACKAGE_PATH", "")
    out: dict[str, str] = {}
    for entry in (e for e in text.split(os.pathsep) if e):
        d = Path(entry)
        if not d.is_dir():
            continue
        out.setdefault(d.name, str(d))
        for child in sorted(d.iterdir()):
            if child.is_dir():
                out.setdefault(child.name, str(child))
    return out


@lru_cache(maxsize=64)
def installed_share_dir(pkg: str) -> Path | None:
    """The ``share/<pkg>`` folder of the installed Python distribution named ``pkg``, or None.

    A distribution that ships a ROS package (a cmeel wheel such as ``example-robot-data``) lists files
    under ``<prefix>/share/<pkg>/``; the folder is derived from the first such file the distribution's
    record names, so no install prefix is assumed.
    """
    from importlib import metadata

    try:
        dist = metadata.distribution(pkg)
    except metadata.PackageNotFoundError:
        return None
    for f in dist.files or ():
        parts = Path(str(f)).parts
        for i in range(len(parts) - 2):
            if parts[i] == "share" and parts[i + 1] == pkg:
                folder = Path(str(dist.locate_file(Path(*parts[:i + 2]))))
                return folder if folder.is_dir() else None
    return None


def package_candidates(pkg: str, rest: str, start_dir: str | os.PathLike | None,
                       package_dirs: Mapping[str, str] | None = None) -> list[Path]:
    """The paths ``package://pkg/rest`` may mean, in the order they are tried.

    First the package's directory from ``package_dirs`` or ``ROS_PACKAGE_PATH``, then the share folder
    of an installed distribution of that name (:func:`installed_share_dir`), then each ancestor of
    ``start_dir`` that is named ``pkg`` or holds a folder named ``pkg``.
    """
    dirs = {**ros_package_dirs(), **dict(package_dirs or {})}
    out = [Path(dirs[pkg]) / rest] if pkg in dirs else []
    share = installed_share_dir(pkg)
    if share is not None:
        out.append(share / rest)
    if start_dir is not None:
        d = Path(start_dir).resolve()
        for anc in [d, *d.parents]:
            if anc.name == pkg:
                out.append(anc / rest)
            out.append(anc / pkg / rest)
    return out


def resolve_urdf_reference(ref: str, base_dir: str | os.PathLike | None) -> tuple[Path, list[Path]]:
    """Turn a URDF reference into a path: ``pybullet_data:<rel>``, ``package://pkg/rel``, or a file path.

    Args:
        ref: the reference as a user wrote it.
        base_dir: the folder relative paths and ``package://`` searches start from.

    Returns:
        ``(path, tried)``: the first existing candidate (or the first candidate when none exists) and
        every candidate tried, so a caller can name them in an error.
    """
    if ref.startswith(PYBULLET_DATA_PREFIX):
        import pybullet_data

        tried = [Path(pybullet_data.getDataPath()) / ref[len(PYBULLET_DATA_PREFIX):].lstrip("/")]
    elif ref.startswith(PACKAGE_PREFIX):
        pkg, _, rest = ref[len(PACKAGE_PREFIX):].partition("/")
        tried = package_candidates(pkg, rest, base_dir)
    else:
        p = Path(ref[len("file://"):] if ref.startswith("file://") else ref).expanduser()
        tried = [p if p.is_absolute() or base_dir is None else Path(base_dir) / p]
    for c in tried:
        if c.is_file():
            return c.resolve(), tried
    for c in tried:  # there but not a regular file (a FIFO, a device): the reader names what it is
        if os.path.lexists(c):
            return c, tried
    return (tried[0] if tried else Path(ref)), tried
