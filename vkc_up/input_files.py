"""How every input file's bytes are obtained: regular files only, within a size cap, decoded strictly.

Task files, robot files, URDF, SRDF, PDDL and saved trajectories are read through :func:`read_bytes` /
:func:`read_text`, which

- open without following a FIFO's wait for a writer (``O_NONBLOCK``) and refuse anything that is
  not a regular file once opened (a FIFO, a socket, a device such as ``/dev/zero`` or
  ``/dev/urandom`` behind a symbolic link, a folder): such a file has no size to cap and may never end;
- refuse a file larger than its kind's cap before reading it, and read at most the cap (a file that
  grows while being read is cut off there and refused), so no input costs more memory than its cap;
- decode as UTF-8 and report a decoding error by its line and byte offset only;
- quote no byte of the file in any message (a path a user should not have named, ``/etc/shadow``,
  is never echoed), and name the cap a file exceeds.

Errors are raised as the caller's error class (``error=``), so each area keeps its own
(:class:`~vkc_up.errors.TaskSpecError`, :class:`~vkc_up.errors.UrdfError`, ...). Mesh files, which
PyBullet reads itself, are checked by :func:`check_regular_file` (type and size, no read).

:func:`load_yaml` (:func:`strict_yaml_loader`) is the YAML reader of every input file: PyYAML's safe
loader refusing duplicate keys (PyYAML keeps the last value silently; a user who wrote a key twice
meant one of them).
"""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import Any

from vkc_up.errors import VkcError

MIB = 1024 * 1024

#: the size caps of each kind of input file, bytes (the largest shipped file of each kind is well below)
MAX_TASK_BYTES = 4 * MIB
MAX_ROBOT_FILE_BYTES = 1 * MIB
MAX_URDF_BYTES = 16 * MIB
MAX_SRDF_BYTES = 4 * MIB
MAX_MESH_BYTES = 64 * MIB
MAX_PDDL_BYTES = 10 * MIB
MAX_TRAJECTORY_BYTES = 256 * MIB

_CHUNK = 1 << 20


def _cap(n: int) -> str:
    return f"{n // MIB} MB" if n % MIB == 0 else f"{n} bytes"


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    return "not a regular file"


def _open(path: Path, what: str, error: type[VkcError]) -> int:
    try:
        return os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except FileNotFoundError:
        raise error(f"{path}: no such {what} file (it does not exist)") from None
    except OSError as err:
        try:  # a socket cannot be opened at all: name the kind of file rather than the errno
            mode = os.stat(path).st_mode
        except OSError:
            mode = stat.S_IFREG
        if not stat.S_ISREG(mode):
            raise error(f"{path}: the {what} file is {_kind(mode)}, not a regular file") from None
        raise error(f"{path}: cannot read the {what} file: {err.strerror or type(err).__name__}") from None


def _check_stat(st: os.stat_result, path: Path, what: str, max_bytes: int, error: type[VkcError]) -> None:
    if not stat.S_ISREG(st.st_mode):
        raise error(f"{path}: the {what} file is {_kind(st.st_mode)}, not a regular file")
    if st.st_size > max_bytes:
        raise error(f"{path}: the {what} file is {st.st_size / 1e6:.1f} MB, more than the "
                    f"{_cap(max_bytes)} cap on {what} files")


def check_regular_file(path: str | os.PathLike, what: str, max_bytes: int,
                       error: type[VkcError] = VkcError) -> Path:
    """Check, without reading it, that ``path`` is a regular file of at most ``max_bytes``; returns it."""
    path = Path(path)
    fd = _open(path, what, error)
    try:
        _check_stat(os.fstat(fd), path, what, max_bytes, error)
    finally:
        os.close(fd)
    return path


def read_bytes(path: str | os.PathLike, what: str, max_bytes: int, error: type[VkcError] = VkcError) -> bytes:
    """The bytes of the regular file ``path``, at most ``max_bytes`` of them (see the module docstring).

    Args:
        path: the file.
        what: its kind, for messages ("task", "URDF", ...).
        max_bytes: the cap.
        error: the error class to raise.
    """
    path = Path(path)
    fd = _open(path, what, error)
    try:
        _check_stat(os.fstat(fd), path, what, max_bytes, error)
        chunks, total = [], 0
        while True:
            try:
                chunk = os.read(fd, min(_CHUNK, max_bytes + 1 - total))
            except OSError as err:
                raise error(f"{path}: cannot read the {what} file: {err.strerror or type(err).__name__}") from None
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
            if total > max_bytes:  # it grew while being read
                raise error(f"{path}: the {what} file is more than the {_cap(max_bytes)} cap on {what} files")
    finally:
        os.close(fd)
    return b"".join(chunks)


def decode(data: bytes, path: str | os.PathLike, what: str, error: type[VkcError] = VkcError) -> str:
    """``data`` as UTF-8 text; a decoding error names the line and byte, never the content."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data[:err.start].count(b"\n") + 1
        col = err.start - (data.rfind(b"\n", 0, err.start) + 1) + 1
        raise error(f"{path}:{line}: not UTF-8 text (byte 0x{data[err.start]:02x} at column {col}; a "
                    f"{what} file must be UTF-8)") from None


def read_text(path: str | os.PathLike, what: str, max_bytes: int, error: type[VkcError] = VkcError) -> str:
    """:func:`read_bytes`, decoded by :func:`decode`."""
    return decode(read_bytes(path, what, max_bytes, error), path, what, error)


def strict_yaml_loader():
    """PyYAML's safe loader refusing a key written twice in one mapping (PyYAML keeps the last value
    silently), a key that is a list or a mapping, and merge keys (``<<``). A class, to subclass."""
    import yaml

    from vkc_up.errors import brief

    class StrictLoader(yaml.SafeLoader):
        pass

    def construct_mapping(loader, node, deep=False):
        keys: set[Any] = set()
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                raise yaml.constructor.ConstructorError(
                    None, None, "merge keys ('<<') are not supported; write the entries out",
                    key_node.start_mark)
            if not isinstance(key_node, yaml.ScalarNode):
                raise yaml.constructor.ConstructorError(
                    None, None, "a mapping key must be a name, not a list or a mapping", key_node.start_mark)
            key = loader.construct_object(key_node, deep=deep)
            if key in keys:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {brief(key, 80)}", key_node.start_mark)
            keys.add(key)
        return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)

    StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, construct_mapping)
    return StrictLoader


def yaml_error_text(err: Exception) -> str:
    """A YAML error as one line: what is wrong and where (line, column), never the quoted source text
    PyYAML's own message carries."""
    mark = getattr(err, "problem_mark", None)
    problem = getattr(err, "problem", None) or "malformed YAML"
    at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    return " ".join(f"{problem}{at}".split())


_LOADER: Any = None


def load_yaml(text: str) -> Any:
    """YAML ``text`` read by :func:`strict_yaml_loader` (its refusals raise ``yaml.YAMLError``)."""
    import yaml

    global _LOADER
    if _LOADER is None:
        _LOADER = strict_yaml_loader()
    return yaml.load(text, Loader=_LOADER)  # noqa: S506 - a SafeLoader subclass
