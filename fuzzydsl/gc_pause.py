"""Reading and compiling without the cyclic garbage collector.

A big system (a full table of thousands of rules) is made of hundreds of thousands of small
objects that all live on; each collection the allocations trigger walks them again, which
took up to half the time of reading and compiling such a file, to free nothing. Garbage
in cycles made meanwhile is freed by the next collection after the pause.
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def gc_paused() -> Iterator[None]:
    """Disable the cyclic collector for the block (re-enabled after, if it was on)."""
    collecting = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if collecting:
            gc.enable()
