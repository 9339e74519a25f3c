"""Every fuzzydsl module imported before the first Hypothesis draw.

Hypothesis (6.131 on) draws about one value in twenty from the literals of the local modules
imported so far, and fuzzydsl's are local: a derandomized test's examples then depended on
which modules earlier tests (or the other collected files) had imported, so
test_c_strict_fuzz.py::test_random_systems_strict_and_equal drew other systems, and passed or
failed, by file order. With every module loaded at collection the pool is the same whatever
runs first."""

from __future__ import annotations

import importlib
import pkgutil

import fuzzydsl


def import_every_module() -> list[str]:
    """Import every module of the package; the names of those that fail (an optional
    dependency missing: the same in every order, so the pool still does not depend on it)."""
    failed = []
    for m in pkgutil.walk_packages(fuzzydsl.__path__, "fuzzydsl."):
        try:
            importlib.import_module(m.name)
        except Exception:  # noqa: BLE001 - any import error leaves the pool order-independent
            failed.append(m.name)
    return failed


import_every_module()
