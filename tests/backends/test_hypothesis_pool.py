"""The derandomized random-system tests draw the same systems whatever was imported before
them (conftest.py loads every fuzzydsl module before the first draw)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent

#: draws one derandomized batch, after importing the modules named on the command line
SCRIPT = """
import hashlib, importlib, sys
for name in sys.argv[1:]:
    importlib.import_module(name)
sys.path.insert(0, {here!r})
from conftest import import_every_module
pass  # TMP2
from hypothesis import HealthCheck, given, settings, strategies as st
from fuzzydsl.testing import systems
seen = []
@settings(max_examples=3, deadline=None, derandomize=True, database=None,
          suppress_health_check=list(HealthCheck))
@given(st.lists(systems(max_rules=3), min_size=2, max_size=2))
def draw(batch):
    seen.append(hashlib.sha1(repr(batch).encode()).hexdigest())
draw()
print(" ".join(seen))
"""


def _draws(*first: str) -> str:
    proc = subprocess.run([sys.executable, "-c", SCRIPT.format(here=str(HERE)), *first],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc.stdout.strip()


def test_random_systems_do_not_depend_on_earlier_imports() -> None:
    # the robot and interop modules first (as another test file would import them), or not
    assert _draws() == _draws("fuzzydsl.robot", "fuzzydsl.interop.fis", "fuzzydsl.control")
