"""Public names of a package that load on first use (PEP 562 module ``__getattr__`` / ``__dir__``).

``import vkc_up`` and ``import vkc_up.domains`` must stay cheap (the command line's ``--help`` imports
them), while their public names live in modules that import unified-planning, numpy or PyBullet.
"""

from __future__ import annotations

import importlib
import sys
from typing import Callable, Iterable, Mapping


def lazy_attributes(package: str, table: Mapping[str, str],
                    public: Iterable[str]) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """The ``__getattr__`` and ``__dir__`` of ``package``: ``table`` maps a name to the module that
    defines it; a name is imported on first access and then kept in the package's namespace."""
    public = list(public)

    def __getattr__(name: str):
        module = table.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module), name)
        setattr(sys.modules[package], name, value)  # later look-ups skip this function
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(public))

    return __getattr__, __dir__
