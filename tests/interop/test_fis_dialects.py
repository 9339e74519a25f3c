"""``.fis`` dialects (matlab / octave / fuzzylite) and MATLAB files as MATLAB writes them:
duplicate MF names, ``mamfis``/``sugfis``, ``Version=3.0``, Octave's hedges, constraints and
refusals. (Octave itself is the oracle in test_peer_octave.py; these need no Octave.)"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import fuzzydsl
from fuzzydsl.cli.main import main
from fuzzydsl.errors import FzError, FzWarning
from fuzzydsl.interop import fcl, fis
from fuzzydsl.ir import nodes as ir
from fuzzydsl.semantics.hedges import apply_hedges

HEAD = """[System]
Name='t'
Type='{type}'
Version={version}
NumInputs=1
NumOutputs=1
NumRules={n}
AndMethod='min'
OrMethod='max'
ImpMethod='min'
AggMethod='max'
DefuzzMethod='{defuzz}'

[Input1]
Name='x'
Range=[0 10]
NumMFs=2
MF1='lo':'trimf',[-10 0 10]
MF2='hi':'trimf',[0 10 20]
"""


def _sugeno(rules: str, outs: str = "MF1='k':'constant',[1]\nMF2='k':'constant',[3]",
            version: str = "2.0", type_: str = "sugeno", n: int | None = None) -> str:
    n_mfs = outs.count("MF")
    nr = n if n is not None else len(rules.strip().splitlines())
    return (HEAD.format(type=type_, version=version, n=nr, defuzz="wtaver")
            + f"\n[Output1]\nName='y'\nRange=[0 5]\nNumMFs={n_mfs}\n{outs}\n\n[Rules]\n{rules}\n")


def test_duplicate_mf_names_are_renamed_with_a_warning_naming_the_line() -> None:
    text = _sugeno("1, 1 (1) : 1\n2, 2 (1) : 1")
    with pytest.warns(FzWarning) as record:
        s = fis.loads(text, "dup.fis")
    assert [t.name for t in s.outputs[0].terms] == ["k", "k_2"]
    message = record[0].message
    assert isinstance(message, FzWarning)
    assert message.span is not None and message.span.line == text.splitlines().index(
        "MF2='k':'constant',[3]") + 1
    assert "k_2" in str(message)
    # rules keep pointing at the MF by index: the second rule concludes k_2 (= 3)
    assert s.blocks[0].items[1].consequents[0].term == "k_2"
    y = fuzzydsl.compile(s, target="numpy").evaluate(np.array([[10.0]]))
    assert float(np.asarray(y).ravel()[0]) == 3.0


def test_duplicate_names_avoid_names_already_taken() -> None:
    outs = "MF1='k':'constant',[1]\nMF2='k_2':'constant',[2]\nMF3='k':'constant',[3]"
    with pytest.warns(FzWarning):
        s = fis.loads(_sugeno("1, 3 (1) : 1", outs), "dup.fis")
    assert [t.name for t in s.outputs[0].terms] == ["k", "k_2", "k_3"]
    assert s.blocks[0].items[0].consequents[0].term == "k_3"


def test_the_cli_prints_the_warning_with_its_place(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "dup.fis"
    path.write_text(_sugeno("1, 1 (1) : 1\n2, 2 (1) : 1"))
    assert main(["eval", str(path), "x=10"]) == 0
    out, err = capsys.readouterr()
    assert out.splitlines() == ["y", "3.0"]
    assert f"{path}:" in err and "warning:" in err and "k_2" in err


def test_mamfis_sugfis_and_version_3_are_matlab() -> None:
    s = fis.loads(_sugeno("1, 1 (1) : 1", "MF1='k':'constant',[1]", version="3.0",
                          type_="sugfis"), "v3.fis")
    assert s.outputs[0].default == 2.5  # MATLAB's midpoint default: the matlab dialect
    text = HEAD.format(type="mamfis", version="3.0", n=1, defuzz="centroid") + (
        "\n[Output1]\nName='y'\nRange=[0 5]\nNumMFs=1\nMF1='m':'trimf',[0 2.5 5]\n\n"
        "[Rules]\n1, 1 (1) : 1\n")
    m = fis.loads(text.replace("Version=3.0", "Version=3.0\nDisableStructuralChecks=0"), "m.fis")
    assert m.outputs[0].defuzzifier == ir.Defuzzifier("centroid", 101, "linspace")


def test_custom_membership_function_is_refused_with_a_reason() -> None:
    text = _sugeno("1, 1 (1) : 1", "MF1='k':'constant',[1]").replace("'trimf'", "'mymf'", 1)
    with pytest.raises(FzError, match="unsupported membership function type 'mymf'"):
        fis.loads(text, "c.fis")


@pytest.mark.parametrize(("code", "hedges"), [
    ("2.3", ("pow_3",)), ("2.05", ("somewhat",)), ("2.2", ("very",)), ("2.4", ("very", "very")),
    ("-2.15", ("not", "pow_1_5")), ("2.1", ()), ("-2", ("not",)),
])
def test_octave_rule_codes_become_power_hedges(code: str, hedges: tuple[str, ...]) -> None:
    s = fis.loads(_sugeno(f"{code}, 1 (1) : 1", "MF1='k':'constant',[1]"), "h.fis",
                  dialect="octave")
    p = s.blocks[0].items[0].antecedent
    assert isinstance(p, ir.Proposition) and p.hedges == hedges and p.term == "hi"


def test_octave_sugeno_consequent_hedge_is_a_root_of_the_degree() -> None:
    s = fis.loads(_sugeno("2, 1.3 (1) : 1", "MF1='k':'constant',[1]"), "h.fis",
                  dialect="octave")
    assert s.blocks[0].items[0].consequents[0].hedges == ("root_3",)
    assert apply_hedges(("root_3",), 0.125) == pytest.approx(0.5)
    assert apply_hedges(("pow_1_5",), 0.25) == pytest.approx(0.125)


def test_the_matlab_dialect_refuses_octave_only_hedges_pointing_at_octave() -> None:
    with pytest.raises(FzError, match="dialect 'octave'"):
        fis.loads(_sugeno("2.3, 1 (1) : 1", "MF1='k':'constant',[1]"), "h.fis")


def test_octave_semantics_are_stated_in_the_ir() -> None:
    s = fis.loads(_sugeno("1, 1 (1) : 1\n2, 1 (1) : 1", "MF1='k':'constant',[1]"), "o.fis",
                  dialect="octave")
    assert s.outputs[0].aggregation == "maximum"  # Octave joins equal outputs with AggMethod
    assert math.isnan(s.outputs[0].default)
    assert s.blocks[0].activation == ir.Activation("threshold", (0.0,), ">")
    m = fis.loads(HEAD.format(type="mamdani", version="2.0", n=1, defuzz="centroid") + (
        "\n[Output1]\nName='y'\nRange=[0 5]\nNumMFs=1\nMF1='m':'trimf',[0 2.5 5]\n\n"
        "[Rules]\n1, 1 (1) : 1\n"), "m.fis", dialect="octave")
    assert m.outputs[0].defuzzifier == ir.Defuzzifier("centroid", 101, "trapezoid")


def test_octave_equal_sugeno_terms_are_joined_as_octave_joins_equal_values() -> None:
    outs = "MF1='a':'constant',[2]\nMF2='b':'constant',[2]\nMF3='c':'constant',[4]"
    s = fis.loads(_sugeno("1, 1 (1) : 1\n1, 2 (1) : 1\n2, 3 (1) : 1", outs), "e.fis",
                  dialect="octave")
    assert [r.consequents[0].term for r in s.blocks[0].items] == ["a", "a", "c"]
    y = fuzzydsl.compile(s, target="numpy").evaluate(np.array([[5.0]]))
    # max(0.5, 0.5) at 2 and 0.5 at 4: (0.5*2 + 0.5*4) / 1 = 3 (MATLAB: 8/3)
    assert float(np.asarray(y).ravel()[0]) == pytest.approx(3.0)


@pytest.mark.parametrize(("change", "message"), [
    (("'trimf',[-10 0 10]", "'trapmf',[0 0 1 3]"), "a < b <= c < d"),
    (("DefuzzMethod='wtaver'", "DefuzzMethod='centroid'"), "list of rule outputs"),
])
def test_octave_refuses_what_octave_refuses_or_cannot_be_stated(change: tuple[str, str],
                                                                 message: str) -> None:
    text = _sugeno("1, 1 (1) : 1", "MF1='k':'constant',[1]").replace(*change)
    with pytest.raises(FzError, match=message):
        fis.loads(text, "r.fis", dialect="octave")


def test_octave_refuses_hedged_mamdani_consequents_and_the_bisector() -> None:
    base = HEAD.format(type="mamdani", version="2.0", n=1, defuzz="{d}") + (
        "\n[Output1]\nName='y'\nRange=[0 5]\nNumMFs=1\nMF1='m':'trimf',[0 2.5 5]\n\n"
        "[Rules]\n1, {c} (1) : 1\n")
    with pytest.raises(FzError, match="output membership function"):
        fis.loads(base.format(d="centroid", c="1.2"), "m.fis", dialect="octave")
    with pytest.raises(FzError, match="sample point"):
        fis.loads(base.format(d="bisector", c="1"), "m.fis", dialect="octave")


def test_octave_single_drastic_antecedent_is_the_norm_of_itself() -> None:
    text = _sugeno("1, 1 (1) : 1", "MF1='k':'constant',[1]").replace(
        "AndMethod='min'", "AndMethod='drastic_product'")
    s = fis.loads(text, "d.fis", dialect="octave")
    a = s.blocks[0].items[0].antecedent
    assert isinstance(a, ir.And) and a.left == a.right


def test_octave_export_round_trips_and_refuses_what_octave_cannot_hold() -> None:
    text = _sugeno("-2.3, 1.3 (0.5) : 1\n1, 2 (1) : 1",
                   "MF1='a':'constant',[1]\nMF2='b':'linear',[0.5 1]")
    s = fis.loads(text, "x.fis", dialect="octave")
    back = fis.loads(fis.dumps(s, dialect="octave"), "y.fis", dialect="octave")
    X = np.linspace(0, 10, 7)[:, None]
    np.testing.assert_array_equal(fuzzydsl.compile(s, target="numpy").evaluate(X),
                                  fuzzydsl.compile(back, target="numpy").evaluate(X))
    tipper = fuzzydsl.load(Path(__file__).resolve().parents[2] / "rules/examples/tipper.fz")
    with pytest.raises(FzError, match="trapmf requires a < b <= c < d"):
        fis.dumps(tipper, dialect="octave")


def test_load_takes_a_dialect_for_fis_only(tmp_path: Path) -> None:
    path = tmp_path / "h.fis"
    path.write_text(_sugeno("2.3, 1 (1) : 1", "MF1='k':'constant',[1]"))
    assert fuzzydsl.load(path, dialect="octave").blocks[0].items[0].antecedent.hedges == (
        "pow_3",)
    with pytest.raises(FzError, match="unknown dialect"):
        fuzzydsl.load(path, dialect="scilab")
    fz = Path(__file__).resolve().parents[2] / "rules/examples/tipper.fz"
    with pytest.raises(FzError, match=".fis files only"):
        fuzzydsl.load(fz, dialect="octave")


@pytest.mark.parametrize("command", ["check", "eval", "convert", "compile"])
def test_every_command_takes_dialect(tmp_path: Path, command: str,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "h.fis"
    path.write_text(_sugeno("2.3, 1 (1) : 1", "MF1='k':'constant',[1]"))
    args = {"check": ["check", str(path)], "eval": ["eval", str(path), "x=7"],
            "convert": ["convert", str(path), str(tmp_path / "h.json")],
            "compile": ["compile", str(path), "-o", str(tmp_path / "h.h")]}[command]
    assert main(args) == 1  # MATLAB dialect: .3 refused
    capsys.readouterr()
    assert main([*args, "--dialect", "octave"]) == 0, capsys.readouterr().err


def test_fcl_duplicate_terms_keep_fuzzylites_meaning_with_a_warning() -> None:
    text = """FUNCTION_BLOCK t
VAR_INPUT x : REAL; END_VAR
VAR_OUTPUT y : REAL; END_VAR
FUZZIFY x
  RANGE := (0.0 .. 1.0);
  TERM a := (0.0, 0.0) (1.0, 1.0);
END_FUZZIFY
DEFUZZIFY y
  RANGE := (0.0 .. 9.0);
  TERM k := 1.0;
  TERM k := 4.0;
  METHOD : COGS;
  DEFAULT := nan;
END_DEFUZZIFY
RULEBLOCK r
  AND : MIN;
  RULE 1 : IF x IS a THEN y IS k;
END_RULEBLOCK
END_FUNCTION_BLOCK
"""
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        s = fcl.loads(text, "d.fcl")
    assert any(isinstance(w.message, FzWarning) for w in record)
    assert [(t.name, t.params) for t in s.outputs[0].terms] == [("k_1", (1.0,)), ("k", (4.0,))]


def test_octave_systems_agree_across_backends_and_refuse_where_they_cannot_go() -> None:
    """Random Octave systems read with dialect octave: NumPy = reference semantics; the C
    backend gives the same or refuses the trapezoid centroid with its reason; FLL/FCL exports
    refuse power hedges with theirs."""
    import sys

    from fuzzydsl.interop import fll
    from fuzzydsl.semantics.reference import evaluate as reference

    sys.path.insert(0, str(Path(__file__).parent))
    from octave_systems import random_fis, random_inputs

    rng = np.random.default_rng(5)
    c_checked = 0
    for i in range(12):
        text, ranges = random_fis(rng, f"r{i}")
        s = fis.loads(text, "r.fis", dialect="octave")
        X = random_inputs(rng, ranges, 6)
        want = np.asarray(reference(s, X), float)
        got = np.asarray(fuzzydsl.compile(s, target="numpy").evaluate(X), float)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9 * 30, equal_nan=True)
        powers = any(h.startswith(("pow_", "root_")) for b in s.blocks for r in b.items
                     for p in (*_props(r.antecedent), *r.consequents) for h in p.hedges)
        if powers:
            with pytest.raises(FzError, match="cannot export to FLL"):
                fll.dumps(s)
        if i < 4:
            trapz = any(o.defuzzifier is not None and o.defuzzifier.grid == "trapezoid"
                        for o in s.outputs)
            if trapz:
                with pytest.raises(FzError, match="trapezoidal-rule centroid"):
                    fuzzydsl.compile(s, target="c")
            else:
                c = np.asarray(fuzzydsl.compile(s, target="c").evaluate(X), float)
                np.testing.assert_allclose(c, want, rtol=0, atol=1e-9 * 30, equal_nan=True)
                c_checked += 1
    assert c_checked >= 1


def _props(a: ir.Antecedent) -> list[ir.Proposition]:
    if isinstance(a, ir.Proposition):
        return [a]
    return _props(a.left) + _props(a.right)


def test_fll_duplicate_terms_warn_naming_the_line() -> None:
    import fuzzylite as fl

    path = Path(fl.__file__).resolve().parent / "examples/takagi_sugeno/matlab/juggler.fll"
    with pytest.warns(FzWarning, match="out1mf") as record:
        fuzzydsl.load(path)
    message = record[0].message
    assert isinstance(message, FzWarning) and message.span is not None
    assert "out1mf" in path.read_text().splitlines()[message.span.line - 1]
