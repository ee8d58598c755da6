"""Extension points by name: what a package's own modules register as they are imported (the cloud's
replanners and risk metrics), for a parameter to choose by name."""
from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable, Iterable
from typing import TypeVar

T = TypeVar("T")


class Registry(dict[str, T]):
    """Things of one kind by name: ``kind`` names them in an error ("replanners")."""

    def __init__(self, kind: str):
        super().__init__()
        self.kind = kind

    def register(self, name: str) -> Callable[[T], T]:
        """Make the decorated thing the one called ``name``; a second of the same name is an error."""
        def add(thing: T) -> T:
            if name in self and self[name] is not thing:
                raise ValueError(f"two {self.kind} are called {name!r}")
            self[name] = thing
            return thing
        return add

    def discover(self, package: str, path: Iterable[str]) -> None:
        """Import every module of ``package`` (at ``path``) whose name does not begin with ``_``, so that
        each registers what it holds; a template (``_template.py``) stays out."""
        for module in pkgutil.iter_modules(path):
            if not module.name.startswith("_"):
                importlib.import_module(f"{package}.{module.name}")
