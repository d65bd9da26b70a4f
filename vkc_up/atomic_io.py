"""Atomic file output: every file vkc_up writes for a user appears whole or not at all.

Each target is written to a temporary file in the same folder, flushed, given the permissions a plain
``open(path, "w")`` would give (``0o666`` less the umask; ``tempfile.mkstemp`` alone would leave it
``0o600``), and moved into place with ``os.replace``. On any error the temporary file is removed.
A folder written whole (:func:`write_folder_atomic`) likewise gets ``0o777`` less the umask, not the
``0o700`` of ``tempfile.mkdtemp``.
"""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator, Mapping


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _file_mode() -> int:
    return 0o666 & ~_umask()


def _dir_mode() -> int:
    return 0o777 & ~_umask()


@contextmanager
def atomic_target(path: str | os.PathLike) -> Iterator[str]:
    """Yield a temporary path beside ``path``; on clean exit it replaces ``path``, else it is removed.

    For writers that want a file name (imageio, PyBullet); the suffix of ``path`` is kept so that
    format detection by suffix still works.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix or ".tmp", dir=path.parent)
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, _file_mode())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_text_atomic(path: str | os.PathLike, text: str, newline: str | None = None) -> Path:
    """Write ``text`` to ``path`` atomically; returns the path."""
    path = Path(path)
    with atomic_target(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline=newline) as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
    return path


def write_files_atomic(out_dir: str | os.PathLike, files: Mapping[str, str],
                       newline: str | None = None) -> dict[str, Path]:
    """Write several text files into ``out_dir``: all are written to temporaries first, then moved.

    If writing any of them fails, none is moved into place and every temporary is removed.
    """
    out_dir = Path(out_dir)
    staged: list[tuple[str, str]] = []
    try:
        for name, text in files.items():
            fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".tmp", dir=out_dir)
            staged.append((name, tmp))
            with os.fdopen(fd, "w", encoding="utf-8", newline=newline) as fh:
                fh.write(text)
                fh.flush()
                os.fsync(fh.fileno())
            os.chmod(tmp, _file_mode())
        out = {}
        for name, tmp in staged:
            os.replace(tmp, out_dir / name)
            out[name] = out_dir / name
        return out
    except BaseException:
        for _, tmp in staged:
            if os.path.exists(tmp):
                os.unlink(tmp)
        raise


def write_folder_atomic(out_dir: str | os.PathLike, files: Mapping[str, str],
                        newline: str | None = None) -> dict[str, Path]:
    """Write ``{file name: text}`` into ``out_dir``, all or nothing.

    An existing folder gets the files through :func:`write_files_atomic` (other files in it are left
    alone). A missing one is built as a hidden temporary folder beside it and renamed into place, so
    that on error nothing of it exists; the folder's parents are created as needed.

    Raises:
        NotADirectoryError: ``out_dir`` exists and is not a folder.
        FileNotFoundError: ``out_dir`` is a symbolic link to nothing.
        OSError: the folder or a file cannot be written (nothing is left behind).
    """
    import shutil

    out = Path(out_dir)
    if out.is_dir():
        return write_files_atomic(out, files, newline=newline)
    if out.exists():
        raise NotADirectoryError(20, "exists and is not a directory", str(out))
    if out.is_symlink():  # dangling: the folder would be made where the link points, errors naming temporaries
        raise FileNotFoundError(2, "a symbolic link to a folder that does not exist", str(out))
    parent = out.resolve().parent
    parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=parent))
    try:
        os.chmod(tmp, _dir_mode())
        write_files_atomic(tmp, files, newline=newline)
        os.rename(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return {name: out / name for name in files}
