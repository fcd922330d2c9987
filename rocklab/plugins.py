"""Plugin registries fed by ``importlib.metadata`` entry points.

Three groups name implementations that a spec chooses by short name:

``rocklab.labtests``        lab-test classes (``ucs``, ``brazilian``, ``triaxial``, ...)
``rocklab.contact_models``  contact-model objects (``linear``, ``parallel_bond``, ...)
``rocklab.analyses``        analysis classes (``anova``, ``regression``, ...)

Behaviour follows xarray's backend registry and ASE's calculators, made stricter for science
code: a plugin that fails to import *warns* and is skipped (it never breaks the host); two
distributions that provide the same name are an *error* naming both, because a silent swap of a
bond model would corrupt results; every entry records its distribution and version so results
can carry provenance. Built-ins are registered through the project's own ``pyproject.toml``,
exactly like third-party plugins.
"""
from __future__ import annotations

import importlib.metadata as md
import warnings
from dataclasses import dataclass
from typing import Any

GROUPS = {
    "labtests": "rocklab.labtests",
    "contact_models": "rocklab.contact_models",
    "analyses": "rocklab.analyses",
}


class PluginWarning(UserWarning):
    """A plugin failed to load; it is skipped."""


class PluginConflictError(RuntimeError):
    """Two distributions provide the same plugin name."""


class UnknownPluginError(KeyError):
    """A name that no installed plugin provides."""

    def __str__(self) -> str:  # KeyError quotes its argument; we want a readable sentence
        return str(self.args[0])


@dataclass(frozen=True)
class PluginInfo:
    """Where a plugin comes from.

    Attributes
    ----------
    name : str
        Short name used in specs.
    group : str
        Entry-point group.
    obj : object
        The loaded object (class or model instance).
    dist : str
        Distribution (package) name that provides it.
    version : str
        Version of that distribution.
    """

    name: str
    group: str
    obj: Any
    dist: str
    version: str

    def provenance(self) -> dict[str, Any]:
        """Name, group, package and version; and the plugin's ``revision`` where it declares
        one (what a lab test reads from its curves: :attr:`rocklab.labtests.brazilian.
        BrazilianTest.revision`)."""
        out: dict[str, Any] = {"name": self.name, "group": self.group, "package": self.dist,
                               "version": self.version}
        revision = getattr(self.obj, "revision", None)
        if isinstance(revision, int):
            out["revision"] = revision
        return out


class Registry:
    """A lazily loaded, name-keyed registry for one entry-point group."""

    def __init__(self, group: str, kind: str):
        self.group = group
        self.kind = kind
        self._items: dict[str, PluginInfo] | None = None
        self._extra: dict[str, PluginInfo] = {}

    # -- loading ---------------------------------------------------------------------------
    def _load(self) -> dict[str, PluginInfo]:
        if self._items is not None:
            return self._items
        items: dict[str, PluginInfo] = {}
        seen: set[tuple[str, str, str]] = set()
        for ep in md.entry_points(group=self.group):
            dist = ep.dist.name if ep.dist is not None else "<unknown>"
            version = ep.dist.version if ep.dist is not None else "0"
            key = (ep.name, ep.value, dist)
            if key in seen:  # the same distribution seen twice on sys.path (editable + site)
                continue
            seen.add(key)
            if ep.name in items:
                other = items[ep.name]
                if other.dist == dist:
                    continue
                raise PluginConflictError(
                    f"{self.group}: the name {ep.name!r} is provided by both "
                    f"{other.dist} {other.version} and {dist} {version}; uninstall one of them"
                )
            try:
                obj = ep.load()
            except Exception as exc:  # a broken plugin must not break rocklab
                warnings.warn(
                    f"{self.group}: plugin {ep.name!r} from {dist} failed to load and is skipped: "
                    f"{type(exc).__name__}: {exc}",
                    PluginWarning,
                    stacklevel=2,
                )
                continue
            items[ep.name] = PluginInfo(ep.name, self.group, obj, dist, version)
        self._items = items
        return items

    def refresh(self) -> None:
        """Forget what was loaded (after installing a plugin in the same process)."""
        self._items = None

    def register(self, name: str, obj: Any, *, dist: str = "<runtime>", version: str = "0",
                 replace: bool = False) -> None:
        """Register an object at run time (tests, notebooks)."""
        if not replace and name in self.all():
            other = self.all()[name]
            raise PluginConflictError(
                f"{self.group}: the name {name!r} is already provided by {other.dist} {other.version}"
            )
        self._extra[name] = PluginInfo(name, self.group, obj, dist, version)

    def all(self) -> dict[str, PluginInfo]:
        out = dict(self._load())
        out.update(self._extra)
        return out

    def names(self) -> list[str]:
        return sorted(self.all())

    def declared_names(self) -> list[str]:
        """Names of the installed and registered plugins, without importing any of them."""
        names = {ep.name for ep in md.entry_points(group=self.group)}
        return sorted(names | set(self._extra))

    def info(self, name: str) -> PluginInfo:
        items = self.all()
        if name not in items:
            avail = ", ".join(sorted(items)) or "(none installed)"
            raise UnknownPluginError(f"unknown {self.kind} {name!r}; available: {avail}")
        return items[name]

    def get(self, name: str) -> Any:
        return self.info(name).obj


labtests = Registry(GROUPS["labtests"], "lab test")
contact_models = Registry(GROUPS["contact_models"], "contact model")
analyses = Registry(GROUPS["analyses"], "analysis")

REGISTRIES = {"labtests": labtests, "contact_models": contact_models, "analyses": analyses}
