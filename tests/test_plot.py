"""``fuzzydsl plot`` and :mod:`fuzzydsl.plot` on every example (issue 16)."""

from __future__ import annotations

import math
from pathlib import Path

import fuzzylite as fl
import numpy as np
import pytest

import fuzzydsl
from fuzzydsl import plot
from fuzzydsl.cli.main import main
from fuzzydsl.errors import FzError
from fuzzydsl.semantics.reference import ReferenceEvaluator

ROOT = Path(__file__).resolve().parents[1]
FL_EXAMPLES = Path(fl.__file__).resolve().parent / "examples"
REPO = sorted(p for p in (ROOT / "rules").rglob("*")
              if p.suffix in (".fz", ".fll", ".fis", ".fcl", ".json"))
PYFUZZYLITE = sorted(FL_EXAMPLES.rglob("*.fll"))
TIPPER = ROOT / "rules" / "examples" / "matlab" / "tipper.fis"
# every repo example and every 25th pyfuzzylite example in the default run, all under `slow`
SAMPLE = set(REPO) | set(PYFUZZYLITE[::25])


def _centre(system: fuzzydsl.ir.System) -> dict[str, float]:
    from fuzzydsl.verify.firing import finite_range

    return {v.name: sum(finite_range(v)) / 2 for v in system.inputs}


def _draw_all(path: Path) -> None:
    system = fuzzydsl.load(str(path))
    figs = [plot.terms_figure(system)]
    if len(system.inputs) >= 2 and system.outputs:
        a, b = system.input_names[:2]
        figs.append(plot.surface_figure(system, a, b, system.output_names[0], points=7))
    if system.inputs and system.outputs:
        figs.append(plot.rules_figure(system, _centre(system), max_rules=6))
    for fig in figs:
        assert fig.axes  # something was drawn
        fig.savefig(__import__("io").BytesIO(), format="png", dpi=20)


def _id(p: Path) -> str:
    return str(p.relative_to(ROOT if p.is_relative_to(ROOT) else FL_EXAMPLES))


@pytest.mark.parametrize("path", sorted(SAMPLE), ids=_id)
def test_draws_examples(path: Path) -> None:
    _draw_all(path)


@pytest.mark.slow
@pytest.mark.parametrize("path", [p for p in PYFUZZYLITE if p not in SAMPLE], ids=_id)
def test_draws_every_pyfuzzylite_example(path: Path) -> None:
    _draw_all(path)


def test_tipper_surface_matches_direct_evaluation() -> None:
    system = fuzzydsl.load(str(TIPPER))
    s = plot.surface_grid(system, "service", "food", "tip", points=11)
    ref = ReferenceEvaluator(system)
    for i, food in enumerate(s.y):
        for j, service in enumerate(s.x):
            want = ref.evaluate(np.array([[service, food]]))[0, 0]
            assert math.isclose(s.z[i, j], want, rel_tol=1e-9, abs_tol=1e-9), (service, food)
    assert s.x[0] == 0 and s.x[-1] == 10 and s.y[0] == 0 and s.y[-1] == 10


def test_surface_holds_other_inputs_at_the_stated_values() -> None:
    system = fuzzydsl.load(str(FL_EXAMPLES / "mamdani" / "matlab" / "mam22.fll"))
    a, b = system.input_names[:2]
    s = plot.surface_grid(system, a, b, system.output_names[1], points=5)
    assert s.held == {}
    ref = ReferenceEvaluator(system)
    assert math.isclose(s.z[2, 3], ref.evaluate(np.array([[s.x[3], s.y[2]]]))[0, 1],
                        rel_tol=1e-9, abs_tol=1e-12)


def test_rule_view_degrees_and_value_are_the_interpreters() -> None:
    system = fuzzydsl.load(str(ROOT / "rules" / "examples" / "tipper.fz"))
    view = plot.rule_view(system, {"service": 3, "food": 8})
    assert [round(r.degree, 6) for r in view.rules] == [0.135335, 0.411112, 0.5]
    want = ReferenceEvaluator(system).evaluate(np.array([[3.0, 8.0]]))[0, 0]
    assert view.outputs["tip"] == want
    grid, mu = view.aggregated["tip"]
    assert len(grid) == 101 and 0 < mu.max() <= 0.5 + 1e-12
    # the clipped consequent of each rule is its term capped at the rule's degree
    for fr in view.rules:
        (_, _, got), = fr.conclusions
        assert got == pytest.approx(fr.degree)


def test_rule_view_needs_every_input() -> None:
    system = fuzzydsl.load(str(TIPPER))
    with pytest.raises(FzError, match="missing: food"):
        plot.rule_view(system, {"service": 3})


def test_notebook_representations() -> None:
    system = fuzzydsl.load(str(TIPPER))
    png = system._repr_png_()
    svg = system._repr_svg_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and svg.lstrip().startswith("<?xml")


@pytest.mark.parametrize("args", [
    ["--terms"], ["--terms", "service"], ["--surface", "service", "food", "tip", "--points", "5"],
    ["--rules", "service=3", "food=8"],
])
@pytest.mark.parametrize("ext", ["png", "svg"])
def test_plot_command(tmp_path: Path, capsys, args: list[str], ext: str) -> None:
    out = tmp_path / f"p.{ext}"
    assert main(["plot", str(TIPPER), *args, "-o", str(out)]) == 0
    head = out.read_bytes()[:16]
    assert head.startswith(b"\x89PNG") if ext == "png" else b"<?xml" in head


@pytest.mark.parametrize("args, message", [
    (["--terms", "sevice"], "did you mean 'service'?"),
    (["--surface", "service", "food", "tipp"], "'tipp' is not an output"),
    (["--surface", "service", "service", "tip"], "two different inputs"),
    (["--rules", "service=3"], "missing: food"),
    (["--rules", "service=x", "food=1"], "'x' is not a number"),
])
def test_plot_command_errors(tmp_path: Path, capsys, args: list[str], message: str) -> None:
    assert main(["plot", str(TIPPER), *args, "-o", str(tmp_path / "p.png")]) == 1
    assert message in capsys.readouterr().err


def test_plot_refuses_other_formats(tmp_path: Path, capsys) -> None:
    assert main(["plot", str(TIPPER), "-o", str(tmp_path / "p.jpg")]) == 1
    assert ".png or .svg" in capsys.readouterr().err
