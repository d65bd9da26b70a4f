"""Registering the LAPKT engines (``iws``, ``siw``, ``bfws``) with unified-planning's engine factory
without importing unified-planning.

Importing :mod:`vkc_up` calls :func:`install`, so that ``OneshotPlanner(name="bfws")`` works for any UP
user after ``import vkc_up``, in whichever order the two are imported.

Why not simply ``factory.add_engine(...)`` at import: reaching a factory constructs UP's environment,
and the factory imports ``unified_planning.engines`` (ConfigSpace, hence ``scipy.stats``) and every
installed planner integration at once -- seconds, which every ``vkc-up`` call and every
``import vkc_up`` would pay whether or not UP's factory is ever used.

How instead: UP's factory module lists its built-in engines in two public module-level tables,
``DEFAULT_ENGINES`` (name -> (module name, class name), imported when a factory is constructed) and
``DEFAULT_ENGINES_PREFERENCE_LIST`` (the order of automatic selection). Our engines are added to those
tables, as names only, when that module has just been executed: a finder on ``sys.meta_path`` waits
for the first import of ``unified_planning.engines.factory`` and runs it with a loader that extends
the tables afterwards. Every factory constructed from then on -- the global environment's or that of
a new ``Environment()`` -- loads our engines exactly as it loads UP's own. If the factory module is
already imported when :func:`install` runs, the tables are extended at once and a global environment
that already exists gets the engines through ``Factory.add_engine``.
"""

from __future__ import annotations

import sys

#: The module that defines the engine classes, and engine name -> class name in it.
ENGINE_MODULE = "vkc_up.planners.lapkt_engine"
ENGINES = {"iws": "IWSEngine", "siw": "SIWEngine", "bfws": "BFWSEngine"}

_FACTORY_MODULE = "unified_planning.engines.factory"
_ENVIRONMENT_MODULE = "unified_planning.environment"


def extend_default_tables(factory_module) -> None:
    """Add our engines to the factory module's built-in engine tables (idempotent)."""
    for name, class_name in ENGINES.items():
        factory_module.DEFAULT_ENGINES.setdefault(name, (ENGINE_MODULE, class_name))
        if name not in factory_module.DEFAULT_ENGINES_PREFERENCE_LIST:
            factory_module.DEFAULT_ENGINES_PREFERENCE_LIST.append(name)


def add_to_factory(factory) -> None:
    """Register our engines with an existing UP ``Factory`` (idempotent); imports the engine module."""
    existing = set(factory.engines)
    for name, class_name in ENGINES.items():
        if name not in existing:
            factory.add_engine(name, ENGINE_MODULE, class_name)


class _ExtendAfterExec:
    """The loader of UP's factory module, followed by :func:`extend_default_tables` on the module.

    (The import system needs only ``create_module`` and ``exec_module``; not deriving from
    ``importlib.abc.Loader`` spares importing ``importlib.abc`` and ``importlib.resources``.)
    """

    def __init__(self, loader, hook: "_FactoryImportHook") -> None:
        self.loader = loader
        self.hook = hook

    def create_module(self, spec):
        return self.loader.create_module(spec)

    def exec_module(self, module) -> None:
        self.hook.uninstall()
        self.loader.exec_module(module)
        extend_default_tables(module)

    def __getattr__(self, name: str):  # get_source, get_resource_reader, ... of the real loader
        return getattr(self.loader, name)


class _FactoryImportHook:
    """Finds nothing itself: hands the spec of UP's factory module, found by the other finders, a
    loader that extends the engine tables once the module has run."""

    def find_spec(self, fullname, path, target=None):
        if fullname != _FACTORY_MODULE:
            return None
        for finder in sys.meta_path:
            if finder is self or not hasattr(finder, "find_spec"):
                continue
            spec = finder.find_spec(fullname, path, target)
            if spec is not None:
                if spec.loader is not None:
                    spec.loader = _ExtendAfterExec(spec.loader, self)
                return spec
        return None

    def uninstall(self) -> None:
        if self in sys.meta_path:
            sys.meta_path.remove(self)


def install() -> None:
    """Make our engines part of every UP factory: now if UP's factory module is loaded, else at its
    first import (see the module docstring). Cheap and idempotent; never imports unified-planning."""
    factory_module = sys.modules.get(_FACTORY_MODULE)
    if factory_module is None:
        if not any(isinstance(f, _FactoryImportHook) for f in sys.meta_path):
            sys.meta_path.insert(0, _FactoryImportHook())
        return
    extend_default_tables(factory_module)
    environment = getattr(sys.modules.get(_ENVIRONMENT_MODULE), "GLOBAL_ENVIRONMENT", None)
    if environment is not None:
        add_to_factory(environment.factory)
