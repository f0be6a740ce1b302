"""Add-ons: how motion, the networked drive and third-party packages plug into a project.

An add-on is a module that registers, when it is imported, what it brings (as python-can's
interfaces do):

- an `Addon`: the top-level project keys it reads (motion: `plant`, `axes`), how it parses them
  into its part of the spec (`spec.addons[name]`), the modules it attaches to a controller built
  from that spec, the keyword settings of `softplc.load` it takes (motion: `plant=`), and the
  instructions it adds to the language (motion: MSO, MAM, ...);
- entries in the extension points of the layers above this one (an axis's `drive:` key, an I/O
  map's `role: drive` device), each a `Registry` of its own layer.

Nothing below the add-ons imports them. `BUILTIN_ADDONS` names the add-on modules shipped with
softplc and the entry-point group `softplc.addons` names those of other installed packages;
when a registry is asked for a name it does not hold, it imports them one by one until one
registers the name. A logic-only project therefore loads none: its keys and mnemonics are the
core's own; one with `axes:` loads the motion add-on alone.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Any, Callable, Generic, Iterable, TypeVar

from softplc.compile.instructions import Instruction
from softplc.compile.instructions import lookup as core_lookup
from softplc.core.errors import ErrorCollector, SoftPLCError
from softplc.core.module import Module
from softplc.core.yaml_source import YMap

#: add-on modules shipped with softplc, imported on demand (python-can's BACKENDS, as data)
BUILTIN_ADDONS = ("softplc.motion.addon", "softplc.drive.addon", "softplc.rig.addon")
ENTRY_POINT_GROUP = "softplc.addons"

T = TypeVar("T")


class Registry(Generic[T]):
    """Named entries of one extension point; a miss loads the add-ons once, then looks again."""

    def __init__(self, what: str):
        self.what = what
        self._entries: dict[str, T] = {}

    def register(self, name: str, entry: T) -> None:
        if name in self._entries and self._entries[name] is not entry:
            raise ValueError(f"{self.what} '{name}' is registered twice")
        self._entries[name] = entry

    def get(self, name: str) -> T | None:
        entry = self._entries.get(name)
        while entry is None and _load_next_addon():
            entry = self._entries.get(name)
        return entry

    def names(self) -> list[str]:
        """Every registered name, all add-ons loaded."""
        while _load_next_addon():
            pass
        return list(self._entries)


@dataclass
class Addon:
    """What an add-on brings to projects (see the module docstring).

    `parse(doc, spec, errors)` reads the add-on's `keys` from the project document and returns
    its configuration (stored as `spec.addons[name]`); `build(config, spec, modules, settings)`
    returns the modules to attach (`modules`: those already given), `settings` holding the
    `softplc.load` keywords of `settings` that were passed."""

    name: str
    keys: tuple[str, ...]
    parse: Callable[[YMap, Any, ErrorCollector], Any]  # (document, the ProjectSpec so far, errors)
    build: Callable[[Any, Any, list[Module], dict[str, Any]], list[Module]]  # (config, ProjectSpec, modules, settings)
    settings: tuple[str, ...] = ()
    instructions: Iterable[Instruction] = field(default_factory=tuple)


ADDONS: Registry[Addon] = Registry("add-on")
SECTIONS: Registry[Addon] = Registry("project key")  # top-level key -> the add-on that reads it
SETTINGS: Registry[Addon] = Registry("load setting")  # softplc.load keyword -> its add-on
INSTRUCTIONS: Registry[Instruction] = Registry("instruction")  # mnemonic (upper case) -> add-on instruction


def register(addon: Addon) -> None:
    """Make an add-on's keys, settings and instructions known (called by the add-on module)."""
    ADDONS.register(addon.name, addon)
    for key in addon.keys:
        SECTIONS.register(key, addon)
    for name in addon.settings:
        SETTINGS.register(name, addon)
    for ins in addon.instructions:
        for mnemonic in ins.names:
            if core_lookup(mnemonic) is not None:
                raise ValueError(f"add-on '{addon.name}': instruction {mnemonic} is a core instruction")
            INSTRUCTIONS.register(mnemonic, ins)


_pending: list[str] | None = None  # add-on modules not imported yet; None: not listed yet


def _load_next_addon() -> bool:
    """Import the next add-on not yet loaded (built-in ones first, then installed ones); False
    when all are. Loading one at a time keeps a project that uses motion from importing the
    drive add-on (and its fieldbus) it does not need."""
    global _pending
    if _pending is None:
        _pending = list(BUILTIN_ADDONS) + [f"entry point {ENTRY_POINT_GROUP}"]
    if not _pending:
        return False
    name = _pending.pop(0)
    if name in BUILTIN_ADDONS:
        importlib.import_module(name)
        return True
    from importlib.metadata import entry_points

    for ep in entry_points(group=ENTRY_POINT_GROUP):
        try:
            ep.load()
        except Exception as exc:  # noqa: BLE001 - another package's add-on: say which, in one line
            raise SoftPLCError(f"softplc: add-on '{ep.name}' ({ep.value}, entry point group {ENTRY_POINT_GROUP}) failed to load: "
                               f"{type(exc).__name__}: {exc}") from None
    return True
