"""A rule block with no rules (issue 14's crash report), through every loader and both
evaluation paths: no rule fires, so each output takes its default (NaN where none is set)."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.ir import serialize
from fuzzydsl.semantics.reference import evaluate

HEAD = """system s {
  kind mamdani
  input x [0, 1] { term lo = triangle(0, 0, 1) term hi = triangle(0, 1, 1) }
  output y [0, 1] { defuzzify centroid aggregate maximum default 0.25
    term lo = triangle(0, 0, 1) term hi = triangle(0, 1, 1) }
"""
FZ = {
    "no block": HEAD + "}\n",
    "empty block": HEAD + "  rules { }\n}\n",
    "settings only": HEAD + "  rules { and minimum implication minimum }\n}\n",
    "header-only table": HEAD + "  rules { and minimum implication minimum table {\n"
                                "    x => y\n  } }\n}\n",
}
FLL = """Engine: e
InputVariable: x
  enabled: true
  range: 0.000 1.000
  term: lo Triangle 0 0 1
OutputVariable: y
  enabled: true
  range: 0.000 1.000
  aggregation: Maximum
  defuzzifier: Centroid 100
  default: 0.25
  term: lo Triangle 0 0 1
RuleBlock: rb
  enabled: true
  conjunction: Minimum
  implication: Minimum
  activation: General
"""
FIS = """[System]
Name='e'
Type='sugeno'
Version=2.0
NumInputs=1
NumOutputs=1
NumRules=0
AndMethod='prod'
OrMethod='probor'
ImpMethod='prod'
AggMethod='sum'
DefuzzMethod='wtaver'

[Input1]
Name='x'
Range=[0 1]
NumMFs=1
MF1='lo':'trimf',[0 0 1]

[Output1]
Name='y'
Range=[0 1]
NumMFs=1
MF1='c':'constant',[0.3]

[Rules]
"""
FCL = """FUNCTION_BLOCK e
VAR_INPUT
  x : REAL;
END_VAR
VAR_OUTPUT
  y : REAL;
END_VAR
FUZZIFY x
  RANGE := (0 .. 1);
  TERM lo := (0, 1) (1, 0);
END_FUZZIFY
DEFUZZIFY y
  RANGE := (0 .. 1);
  TERM lo := (0, 1) (1, 0);
  METHOD : COG;
  DEFAULT := 0.25;
END_DEFUZZIFY
RULEBLOCK rb
  AND : MIN;
  ACT : MIN;
  ACCU : MAX;
END_RULEBLOCK
END_FUNCTION_BLOCK
"""
FILES = {**{f"{k}.fz": v for k, v in FZ.items()}, "e.fll": FLL, "e.fis": FIS, "e.fcl": FCL}
X = np.array([[0.0], [0.2], [0.7], [1.0]])


@pytest.mark.parametrize("name", sorted(FILES))
@pytest.mark.parametrize("resolution", [None, "exact"])
def test_a_block_without_rules_gives_each_output_its_default(
        name: str, resolution: str | None, tmp_path: Path) -> None:
    path = tmp_path / name.replace(" ", "_")
    path.write_text(FILES[name])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # empty blocks are warned about; not the point here
        system = fuzzydsl.load(str(path), resolution=resolution)
    expected = 0.5 if name == "e.fis" else 0.25  # .fis: the middle of the range, as evalfis
    for s in (system, serialize.loads(serialize.dumps(system))):
        for sparse in (True, False):
            ev = fuzzydsl.compile(s, sparse=sparse)
            np.testing.assert_array_equal(ev(X)[:, 0], np.full(len(X), expected))
            np.testing.assert_array_equal(ev(X[1])[0], [expected])
            assert ev(np.zeros((0, 1))).shape == (0, 1)
        np.testing.assert_array_equal(evaluate(s, X)[:, 0], np.full(len(X), expected))
