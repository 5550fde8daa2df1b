"""Lazy public names for a package's ``__init__``: each name's module is imported on first use.

This keeps ``import model`` (and ``model.logs``, ``model.studies``) free of numpy, pandas, scipy and
plotly until a name is actually used, which is what keeps ``robird --help`` fast.
"""

from __future__ import annotations

import importlib
import sys
from typing import Any, Callable, Mapping


def lazy_exports(package: str, homes: Mapping[str, str]) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """A module-level ``__getattr__`` and ``__dir__`` for ``package``.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    homes : mapping of str to str
        Public name -> the module that defines it; a name starting with ``.`` is relative to ``package``.

    Returns
    -------
    (__getattr__, __dir__)
        Assign both at module level. A name found once is stored in the package's namespace, so later
        look-ups skip ``__getattr__``; an unknown name raises AttributeError (which also lets
        ``from package import submodule`` fall back to the submodule).
    """

    def __getattr__(name: str) -> Any:
        home = homes.get(name)
        if home is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(home, package), name)
        setattr(sys.modules[package], name, value)
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(homes))

    return __getattr__, __dir__
