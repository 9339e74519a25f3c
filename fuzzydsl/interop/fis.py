"""MATLAB Fuzzy Logic Toolbox ``.fis`` files: import into the IR (:func:`loads`) and export
(:func:`dumps`, in :mod:`fuzzydsl.interop._fis_writer`).

Three dialects are read (``loads(..., dialect=)``, ``fuzzydsl.load(path, dialect=)``,
``--dialect`` on the CLI):

* **matlab** (the default for ``Version`` < 4 or none): what MATLAB's ``writefis`` writes
  (also ``Type='mamfis'``/``'sugfis'``), with the hedge fractions of rule codes that equal IR
  hedges (``.05`` somewhat, ``.2`` very, ``.4`` very very; others are refused, pointing at
  the octave dialect) and any of the fuzzylite norm names Octave also knows;
* **octave** (never detected, always asked for): GNU Octave's fuzzy-logic-toolkit 0.4.6
  semantics, each difference stated in the IR (power hedges ``pow_K``/``root_K``, Sugeno
  aggregation by ``AggMethod``, the ``trapezoid`` grid, ``threshold > 0`` activation ...; see
  :mod:`fuzzydsl.interop._octave`), and Octave's parameter constraints checked;
* **fuzzylite** (``Version`` >= 4, or a header comment naming fuzzylite): fuzzylite's
  ``FisExporter`` adds terms (``rampmf cosinemf discretemf spikemf rectmf concavemf binarymf
  function``), norms (``einstein_sum`` ...), ``hybrid``/``tsukamoto`` types, hedges encoded in
  the fraction of rule codes (``.05`` somewhat, ``.2`` very, ``.3`` extremely, ``.4`` very
  very, ``.01`` seldom, ``.99`` any), ``# RuleBlock NAME`` comments between rule groups and
  the output keys ``Default``/``LockPrevious``/``LockRange``; an extra last term parameter
  is the term's height.

Semantics with no options are MATLAB's ``evalfis`` (documented at
https://www.mathworks.com/help/fuzzy/evalfis.html):

* integral defuzzifiers sample the output range at 101 points, both ends included
  (``resolution=101, grid="linspace"``); ``fuzzydsl.load(path, resolution=, grid=)``
  replaces either;
* when no rule fires (zero output area) the output is the midpoint of its range: a MATLAB
  dialect output gets ``default = (min + max) / 2``. A fuzzylite dialect output keeps
  fuzzylite's default, NaN, unless the file has ``Default=``;
* ``som``/``lom`` are MATLAB's smallest/largest *absolute* value among the maxima: on a range
  with ``min >= 0`` they are ``smallest_of_maximum``/``largest_of_maximum``, on one with
  ``max <= 0`` the other way round; a range containing both signs is refused in the MATLAB
  dialect (the IR cannot say "smallest absolute value");
* Sugeno outputs (``constant``/``linear``/``function`` terms) use ``weighted_average`` or
  ``weighted_sum`` with no aggregation: every rule contributes on its own, as ``evalfis``;
* inputs are not clamped to their range (``evalfis`` only warns).

``mom`` is fuzzylite's mean of the smallest and largest maximum; MATLAB averages all maximising
samples, which differs only when the maxima are not contiguous.

Names that are not identifiers are rewritten as fuzzylite does (other characters become
``_``). Membership functions of one variable that share a name (valid MATLAB: rules address
MFs by index) are imported as ``NAME``, ``NAME_2``, ... with an
:class:`~fuzzydsl.errors.FzWarning` naming the line. Anything else outside the format (unknown
keys, custom membership functions, a rule with no antecedent ...) raises
:class:`~fuzzydsl.errors.FzError` naming the line.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from fuzzydsl.errors import FzError, Span, warn
from fuzzydsl.interop._fis_text import (
    Line,
    Section,
    detect_dialect,
    identifier,
    integer,
    number,
    split_sections,
    system_values,
    unquote,
    value_range,
)
from fuzzydsl.interop._octave import constraint_violated
from fuzzydsl.interop.fll_parse import parse_formula
from fuzzydsl.ir import nodes as ir
from fuzzydsl.ir.names import (
    DEFUZZIFIER_ALIASES,
    DEFUZZIFIERS,
    INTEGRAL_DEFUZZIFIERS,
    MATLAB_TERMS,
    NORM_ALIASES,
    SNORMS,
    TERM_ALIASES,
    TERM_ARITY,
    TERM_KINDS,
    TNORMS,
    canonical,
    is_identifier,
    power_hedge_name,
)

__all__ = ["loads", "dumps", "MATLAB_RESOLUTION", "MATLAB_GRID", "FIS_EXTRA_TERMS", "HEDGE_CODES",
           "DIALECTS"]

#: the ``.fis`` dialects: MATLAB's evalfis, Octave's fuzzy-logic-toolkit 0.4.6, fuzzylite
DIALECTS = ("matlab", "octave", "fuzzylite")

MATLAB_RESOLUTION = 101  # evalfis's default NumSamplePoints
MATLAB_GRID = "linspace"

#: fuzzylite's extra ``.fis`` term types -> IR kind (parameters already in fuzzylite order)
FIS_EXTRA_TERMS: dict[str, str] = {
    "rampmf": "ramp", "cosinemf": "cosine", "discretemf": "discrete", "spikemf": "spike",
    "rectmf": "rectangle", "concavemf": "concave", "binarymf": "binary",
}

#: fuzzylite's hedge codes: the fraction added to a term index (``not`` is the sign)
HEDGE_CODES: dict[tuple[str, ...], float] = {
    (): 0.0, ("seldom",): 0.01, ("somewhat",): 0.05, ("very",): 0.2, ("extremely",): 0.3,
    ("very", "very"): 0.4, ("any",): 0.99,
}

#: Octave's fuzzy-logic-toolkit hedges (``mu ** (10 * fraction)``) that equal IR hedges
_OCTAVE_HEDGES = ((), ("somewhat",), ("very",), ("very", "very"))
_TYPES = ("mamdani", "sugeno", "hybrid", "tsukamoto", "inverse tsukamoto", "larsen",
          "takagi-sugeno", "takagisugeno")
_SUGENO_KINDS = ("constant", "linear", "function")
_MF = re.compile(r"'(?P<name>[^']*)'\s*:\s*'?(?P<type>[A-Za-z_][A-Za-z0-9_ ]*)'?\s*,"
                 r"\s*\[(?P<params>.*)\]\Z")
_RULE = re.compile(r"(?P<ins>[^,]*),(?P<outs>[^(]*)\((?P<w>[^)]*)\)\s*:\s*(?P<conn>\S+)\Z")


def dumps(system: ir.System, dialect: str | None = None) -> str:
    """The system as ``.fis`` text (see :mod:`fuzzydsl.interop._fis_writer`)."""
    from fuzzydsl.interop._fis_writer import dumps as _dumps

    return _dumps(system, dialect)


def loads(
    text: str, filename: str = "<string>", *, resolution: int | None = None,
    grid: str | None = None, dialect: str | None = None,
) -> ir.System:
    """Parse ``.fis`` text into a validated :class:`fuzzydsl.ir.System`.

    ``dialect`` (``"matlab"``, ``"octave"`` or ``"fuzzylite"``, see :data:`DIALECTS`) overrides
    the detection from ``Version`` (which never picks ``octave``: its files look like MATLAB's);
    ``resolution``/``grid`` replace the integration of integral defuzzifiers (default:
    :data:`MATLAB_RESOLUTION` points, :data:`MATLAB_GRID`).
    """
    from fuzzydsl.interop import validated, with_integration

    sections, mentions_fuzzylite = split_sections(text, filename)
    system_sec = [s for s in sections if s.kind == "System"]
    if len(system_sec) != 1:
        where = system_sec[1].head if system_sec else Span(filename, 1, 1)
        raise FzError("a .fis file needs exactly one [System] section", where)
    sysd = system_values(system_sec[0])
    if dialect is None:
        dialect = detect_dialect(sysd, mentions_fuzzylite)
    elif dialect not in DIALECTS:
        raise FzError(f"unknown .fis dialect '{dialect}'", hint=" or ".join(DIALECTS))
    reader = _Reader(filename, dialect, sysd, sections)
    system = reader.system()
    system = with_integration(system, resolution, grid)
    return validated(system)


def read(path: str | Path, resolution: int | None = None, grid: str | None = None) -> ir.System:
    """Read a ``.fis`` file (see :func:`loads`)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as err:
        raise FzError(f"cannot read file: {err.strerror or err}", Span(str(path))) from None
    return loads(text, str(path), resolution=resolution, grid=grid)


# ---------------------------------------------------------------- the reader


class _Reader:
    def __init__(self, filename: str, dialect: str, sysd: dict[str, Line],
                 sections: list[Section]) -> None:
        self.file = filename
        self.dialect = dialect
        self.sysd = sysd
        self.sections = sections

    @property
    def matlab(self) -> bool:
        """MATLAB's file format (the ``matlab`` and ``octave`` dialects)."""
        return self.dialect in ("matlab", "octave")

    @property
    def octave(self) -> bool:
        return self.dialect == "octave"

    def system(self) -> ir.System:
        sysd = self.sysd
        head = self.sections[0].head
        name = ""
        if "Name" in sysd:
            name = identifier(unquote(sysd["Name"]), sysd["Name"].span(), "system")
        if not name:
            stem = re.sub(r"\W", "_", Path(self.file).stem)
            name = stem if is_identifier(stem) else "fis"
        self.type = unquote(sysd["Type"]).lower() if "Type" in sysd else "mamdani"
        self.type = {"mamfis": "mamdani", "sugfis": "sugeno"}.get(self.type, self.type)
        if self.type not in _TYPES:
            raise FzError(f"unsupported FIS type '{self.type}'", sysd["Type"].span(),
                          hint="mamdani or sugeno (fuzzylite also: hybrid, tsukamoto)")
        if self.matlab and self.type not in ("mamdani", "sugeno"):
            raise FzError(f"type '{self.type}' is not a MATLAB type", sysd["Type"].span())
        inputs = [self._variable(s) for s in self._numbered("Input")]
        self.n_inputs = len(inputs)
        outputs = [self._variable(s) for s in self._numbered("Output")]
        for key, got in (("NumInputs", len(inputs)), ("NumOutputs", len(outputs))):
            if key in sysd and integer(sysd[key]) != got:
                raise FzError(f"{key}={integer(sysd[key])} but the file has {got} section(s)",
                              sysd[key].span())
        self.inputs = tuple(inputs)  # type: ignore[arg-type]
        self.outputs = tuple(outputs)  # type: ignore[arg-type]
        blocks = self._rules()
        n_rules = self.n_file_rules
        if "NumRules" in sysd and integer(sysd["NumRules"]) != n_rules:
            raise FzError(f"NumRules={integer(sysd['NumRules'])} but [Rules] has {n_rules}",
                          sysd["NumRules"].span())
        return ir.System(name, self.inputs, self.outputs, tuple(blocks), None, span=head)

    def _numbered(self, kind: str) -> list[Section]:
        secs = [s for s in self.sections if s.kind == kind]
        for i, s in enumerate(secs, start=1):
            if s.index != i:
                raise FzError(f"expected [{kind}{i}], found [{kind}{s.index}]", s.head)
        return secs

    # ------------------------------------------------------------ variables

    def _variable(self, sec: Section) -> ir.InputVariable | ir.OutputVariable:
        is_output = sec.kind == "Output"
        allowed = ["Name", "Range", "NumMFs", "Enabled"]
        if is_output:
            allowed += ["Default", "LockPrevious", "LockRange"]
        keys: dict[str, Line] = {}
        mfs: list[Line] = []
        for line in sec.lines:
            m = re.fullmatch(r"MF(\d+)", line.key)
            if m:
                if int(m.group(1)) != len(mfs) + 1:
                    raise FzError(f"expected MF{len(mfs) + 1}, found {line.key}", line.span())
                mfs.append(line)
            elif line.key in allowed:
                if line.key in keys:
                    raise FzError(f"'{line.key}' given twice", line.span())
                keys[line.key] = line
            else:
                raise FzError(f"unknown [{sec.kind}{sec.index}] key '{line.key}'", line.span(),
                              hint="known keys: " + ", ".join(allowed) + ", MF1, MF2, ...")
        if "Name" not in keys:
            raise FzError(f"[{sec.kind}{sec.index}] has no Name", sec.head)
        vname = identifier(unquote(keys["Name"]), keys["Name"].span(), "variable")
        if "Range" not in keys:
            raise FzError(f"[{sec.kind}{sec.index}] has no Range", sec.head)
        lo, hi = value_range(keys["Range"])
        if "NumMFs" in keys and integer(keys["NumMFs"]) != len(mfs):
            raise FzError(f"NumMFs={integer(keys['NumMFs'])} but {len(mfs)} MF line(s) follow",
                          keys["NumMFs"].span())
        terms = self._unique_names(vname, [self._term(line, is_output) for line in mfs], mfs)
        enabled = self._flag(keys.get("Enabled"), True)
        span = keys["Name"].span()
        if not is_output:
            return ir.InputVariable(vname, lo, hi, terms, enabled=enabled, span=span)
        defuzzifier, aggregation = self._defuzzifier(vname, terms, lo, hi, sec)
        default = (lo + hi) / 2.0 if self.matlab else math.nan
        if self.octave:
            default = _octave_default(defuzzifier.kind, lo, hi)
        if "Default" in keys:
            default = number(keys["Default"].value, keys["Default"].span(), "Default")
        return ir.OutputVariable(
            vname, lo, hi, terms, defuzzifier, aggregation, default,
            lock_previous=self._flag(keys.get("LockPrevious"), False),
            lock_range=self._flag(keys.get("LockRange"), False),
            enabled=enabled, span=span,
        )

    @staticmethod
    def _unique_names(vname: str, terms: list[ir.Term], mfs: list[Line]) -> tuple[ir.Term, ...]:
        """MATLAB addresses MFs by index, so two may share a name: the later ones get
        ``NAME_2``, ``NAME_3`` ... (a warning names the line); rules keep their index."""
        taken = {t.name for t in terms}
        seen: set[str] = set()
        for i, t in enumerate(terms):
            if t.name in seen:
                k = 2
                while f"{t.name}_{k}" in taken:
                    k += 1
                new = f"{t.name}_{k}"
                taken.add(new)
                warn(f"membership function '{t.name}' of '{vname}' is named again: imported as "
                     f"'{new}' (rules address it by its index, MF{i + 1})", mfs[i].span())
                terms[i] = ir.Term(new, t.kind, t.params, t.height, t.expr, t.span)
            seen.add(terms[i].name)
        return tuple(terms)

    @staticmethod
    def _flag(line: Line | None, default: bool) -> bool:
        if line is None:
            return default
        value = number(line.value, line.span(), line.key)
        if value not in (0.0, 1.0):
            raise FzError(f"'{line.key}' must be 0 or 1, got {line.value}", line.span())
        return value == 1.0

    def _term(self, line: Line, is_output: bool) -> ir.Term:
        m = _MF.match(line.value)
        if m is None:
            raise FzError(f"expected \"'name':'type',[params]\", found '{line.value}'",
                          line.span(), hint="e.g. MF1='poor':'gaussmf',[1.5 0]")
        span = line.span()
        name = identifier(m.group("name"), span, "term")
        mtype = m.group("type").strip()
        key = mtype.lower()
        pcol = line.value_col + m.start("params")
        raw = m.group("params")
        if key == "function":
            if self.matlab:
                raise FzError("'function' terms are a fuzzylite extension, not MATLAB", span)
            expr = parse_formula(raw, self.file, line.line, pcol)
            return ir.Term(name, "function", (), 1.0, expr, span)
        values = [number(p, Span(self.file, line.line, pcol), f"term '{name}'")
                  for p in raw.replace(",", " ").split()]
        if self.octave and key not in ("linear",):
            why = constraint_violated(key, values)
            if why is not None:
                raise FzError(why, span, hint="Octave's evalfis refuses this file")
        if key in MATLAB_TERMS:
            kind, perm = MATLAB_TERMS[key]
        elif key in ("constant", "linear"):
            kind, perm = key, ()
        elif key in FIS_EXTRA_TERMS:
            kind, perm = FIS_EXTRA_TERMS[key], ()
        else:
            found = canonical(mtype, TERM_KINDS, TERM_ALIASES)
            if found is None or self.matlab:
                raise FzError(f"unsupported membership function type '{mtype}'", span,
                              hint="MATLAB types: " + ", ".join(sorted(MATLAB_TERMS))
                              + ", constant, linear")
            kind, perm = found, ()
        if self.matlab and kind not in ("constant", "linear") and key not in MATLAB_TERMS:
            raise FzError(f"'{mtype}' is a fuzzylite extension, not a MATLAB type", span)
        if kind in _SUGENO_KINDS and not is_output:
            raise FzError(f"'{mtype}' terms belong to outputs, not inputs", span)
        return self._shape(name, kind, perm, values, span, mtype)

    def _shape(self, name: str, kind: str, perm: tuple[int, ...], values: list[float],
               span: Span, mtype: str) -> ir.Term:
        height = 1.0
        if kind == "linear":
            if len(values) == self.n_inputs:
                values.append(0.0)
            if len(values) != self.n_inputs + 1:
                raise FzError(
                    f"linear term '{name}' needs {self.n_inputs + 1} parameters (one per "
                    f"input, then the constant), got {len(values)}", span)
            return ir.Term(name, kind, tuple(values), 1.0, None, span)
        if kind == "discrete":
            if len(values) % 2 == 1 and not self.matlab:
                height = values.pop()
            if len(values) < 2 or len(values) % 2:
                raise FzError(f"discrete term '{name}' needs x y pairs", span)
            return ir.Term(name, kind, tuple(values), height, None, span)
        arity = TERM_ARITY[kind]
        assert arity is not None
        if len(values) == arity + 1 and kind != "constant" and not self.matlab:
            height = values.pop()  # fuzzylite: an extra last parameter is the height
        if len(values) != arity:
            raise FzError(f"'{mtype}' term '{name}' takes {arity} parameter(s), got "
                          f"{len(values)}", span)
        if perm:
            values = [values[i] for i in perm]
        return ir.Term(name, kind, tuple(values), height, None, span)

    def _method(self, key: str, choices: tuple[str, ...], aliases: dict[str, str],
                fallback: str | None) -> str | None:
        line = self.sysd.get(key)
        if line is None:
            return fallback
        value = unquote(line)
        found = canonical(value, choices, aliases)
        if found is None:
            raise FzError(f"unsupported {key} '{value}'", line.span(),
                          hint="custom MATLAB functions cannot be imported")
        return found

    def _defuzzifier(self, vname: str, terms: tuple[ir.Term, ...], lo: float, hi: float,
                     sec: Section) -> tuple[ir.Defuzzifier, str | None]:
        kinds = {t.kind in _SUGENO_KINDS for t in terms}
        if len(kinds) > 1:
            raise FzError(f"output '{vname}' mixes constant/linear terms with membership "
                          "functions", sec.head)
        sugeno = kinds == {True}
        line = self.sysd.get("DefuzzMethod")
        default_method = "weighted_average" if sugeno else "centroid"
        method = self._method("DefuzzMethod", DEFUZZIFIERS, DEFUZZIFIER_ALIASES, default_method)
        assert method is not None
        where = line.span() if line is not None else sec.head
        if self.matlab and sugeno != (self.type == "sugeno") and terms:
            raise FzError(f"output '{vname}': a MATLAB {self.type} system cannot have "
                          f"{'constant/linear' if sugeno else 'membership function'} terms",
                          sec.head)
        if self.octave:
            return self._octave_defuzzifier(vname, sugeno, method, where)
        if sugeno or method not in INTEGRAL_DEFUZZIFIERS:
            if method in INTEGRAL_DEFUZZIFIERS:
                method = "weighted_average"  # hybrid files give one method for all outputs
            if self.matlab and not sugeno:
                raise FzError(f"'{method}' needs constant/linear output terms", where)
            return ir.Defuzzifier(method, span=where), None
        if self.matlab and method in ("smallest_of_maximum", "largest_of_maximum"):
            method = self._absolute_maximum(method, vname, lo, hi, where)
        aggregation = self._method("AggMethod", SNORMS, NORM_ALIASES, "maximum")
        return (ir.Defuzzifier(method, MATLAB_RESOLUTION, MATLAB_GRID, span=where),
                aggregation)

    def _octave_defuzzifier(self, vname: str, sugeno: bool, method: str, where: Span
                            ) -> tuple[ir.Defuzzifier, str | None]:
        aggregation = self._method("AggMethod", SNORMS, NORM_ALIASES, "maximum")
        if sugeno:
            if method not in ("weighted_average", "weighted_sum"):
                raise FzError(f"output '{vname}': Octave applies '{method}' to the list of rule "
                              "outputs of a Sugeno system, which has no IR form", where,
                              hint="use wtaver or wtsum")
            # Octave joins rules of equal output value with AggMethod (the IR: by term)
            if aggregation == "hamacher_sum":
                line = self.sysd["AggMethod"]
                warn("Octave joins two Sugeno rule outputs with hamacher_sum(x, y) = (x + y - 2xy)"
                     " / (1 - xy), which is 0/0 = NaN when both are 1; fuzzydsl gives 1 there",
                     line.span())
            return ir.Defuzzifier(method, span=where), aggregation
        if method == "bisector":
            raise FzError(f"output '{vname}': Octave's bisector (fuzzy-logic-toolkit 0.4.6) "
                          "returns the index of a sample point, not a point of the range", where,
                          hint="use centroid, mom, som or lom")
        if method not in INTEGRAL_DEFUZZIFIERS:
            raise FzError(f"'{method}' needs constant/linear output terms", where)
        grid = "trapezoid" if method == "centroid" else "linspace"  # centroid by trapz
        return ir.Defuzzifier(method, MATLAB_RESOLUTION, grid, span=where), aggregation

    @staticmethod
    def _absolute_maximum(method: str, vname: str, lo: float, hi: float, where: Span) -> str:
        # MATLAB's som/lom pick the maximiser of smallest/largest |x|
        if lo >= 0.0:
            return method
        if hi <= 0.0:
            return ("largest_of_maximum" if method == "smallest_of_maximum"
                    else "smallest_of_maximum")
        raise FzError(
            f"output '{vname}': MATLAB's {'som' if 'smallest' in method else 'lom'} takes the "
            f"maximiser of smallest/largest absolute value, which has no IR equivalent on the "
            f"range [{lo}, {hi}] that spans zero", where,
            hint="use centroid/bisector/mom, or a range on one side of zero",
        )

    # ------------------------------------------------------------ rules

    def _rules(self) -> list[ir.RuleBlock]:
        secs = [s for s in self.sections if s.kind == "Rules"]
        if len(secs) > 1:
            raise FzError("more than one [Rules] section", secs[1].head)
        conj = self._method("AndMethod", TNORMS, NORM_ALIASES, "minimum")
        disj = self._method("OrMethod", SNORMS, NORM_ALIASES, "maximum")
        imp = self._method("ImpMethod", TNORMS, NORM_ALIASES, "minimum")
        groups: list[tuple[str, Span | None, list[ir.Rule]]] = [("", None, [])]
        for line in secs[0].lines if secs else []:
            if line.key == "#block":
                if self.matlab:
                    continue
                if groups[-1][2] or groups[-1][0]:
                    groups.append((line.value, line.span(), []))
                else:
                    groups[-1] = (line.value, line.span(), [])
                continue
            groups[-1][2].append(self._rule(line))
        self.n_file_rules = sum(len(rs) for _, _, rs in groups)
        activation = ir.Activation("general")
        if self.octave:
            # evalfis skips a rule whose firing strength is 0 (a negated consequent would count)
            activation = ir.Activation("threshold", (0.0,), ">")
            groups = [(n, sp, _split_hedged(rs)) for n, sp, rs in groups]
        blocks = []
        for name, span, rules in groups:
            bname = identifier(name, span, "rule block") if name else ""
            blocks.append(ir.RuleBlock(bname, tuple(rules), conj, disj, imp,
                                       activation, span=span))
        return [b for b in blocks if b.items or len(blocks) == 1]

    def _rule(self, line: Line) -> ir.Rule:
        span = line.span()
        m = _RULE.match(line.value)
        if m is None:
            raise FzError(f"expected a rule 'in1 in2 ..., out1 ... (weight) : 1|2', found "
                          f"'{line.value}'", span, hint="e.g. 1 2, 1 (1) : 1")
        ins = m.group("ins").split()
        outs = m.group("outs").split()
        if len(ins) != len(self.inputs):
            raise FzError(f"rule has {len(ins)} input code(s), the system has "
                          f"{len(self.inputs)} input(s)", span)
        if len(outs) != len(self.outputs):
            raise FzError(f"rule has {len(outs)} output code(s), the system has "
                          f"{len(self.outputs)} output(s)", span)
        weight = number(m.group("w"), span, "rule weight")
        conn = number(m.group("conn"), span, "rule connection")
        if conn not in (1.0, 2.0):
            raise FzError(f"rule connection must be 1 (and) or 2 (or), got {m.group('conn')}",
                          span)
        props = [p for v, code in zip(self.inputs, ins, strict=True)
                 if (p := self._proposition(v, code, span)) is not None]
        cons = tuple(p for v, code in zip(self.outputs, outs, strict=True)
                     if (p := self._proposition(v, code, span, consequent=True)) is not None)
        if self.octave and len(props) > 2 and self._octave_drastic(conn):
            raise FzError(f"Octave's drastic norms of {len(props)} antecedents are not the "
                          "binary norm applied in turn (no IR form)", span,
                          hint="at most two antecedents with drastic norms")
        if not props:
            raise FzError("rule has no antecedent (every input code is 0)", span,
                          hint="a .fis rule must test at least one input")
        if not cons:
            raise FzError("rule has no consequent (every output code is 0)", span)
        for p in cons:
            if p.term is None:
                raise FzError(f"'any' cannot be a consequent (output '{p.variable}')", span)
        antecedent: ir.Antecedent = props[0]
        if self.octave and len(props) == 1 and self._octave_drastic(conn):
            # Octave applies the rule's norm to a single antecedent too: drastic_product([mu])
            # is mu only when mu == 1 (else 0), drastic_sum([mu]) 1 for any mu > 0; the binary
            # norm of mu with itself is the same
            joined = ir.And if conn == 1.0 else ir.Or
            antecedent = joined(props[0], props[0], span)
        for p in props[1:]:
            antecedent = ir.And(antecedent, p, span) if conn == 1.0 else ir.Or(antecedent, p, span)
        return ir.Rule(antecedent, cons, weight, True, span)

    def _proposition(self, var: ir.InputVariable | ir.OutputVariable, code_text: str,
                     span: Span, consequent: bool = False) -> ir.Proposition | None:
        code = number(code_text, span, "rule code")
        if code == 0.0:
            return None
        if self.octave:
            return self._octave_proposition(var, code, code_text, span, consequent)
        magnitude = abs(code)
        index = math.floor(magnitude + 1e-9)
        frac = magnitude - index
        hedges: tuple[str, ...] | None = None
        for hs, value in HEDGE_CODES.items():
            if abs(frac - value) < 1e-6:
                hedges = hs
        if abs(frac - 1.0) < 1e-6:  # 0.999999 written for 1
            index, hedges = index + 1, ()
        if hedges is None:
            raise FzError(f"rule code {code_text} for '{var.name}' is not a term index with a "
                          "known hedge fraction", span)
        if self.matlab and hedges not in _OCTAVE_HEDGES:
            # Octave raises mu to 10 x the fraction: .3 is mu^3, not fuzzylite's extremely
            raise FzError(
                f"rule code {code_text} for '{var.name}': the hedge fraction has no IR hedge in "
                "the MATLAB dialect", span,
                hint="read it with dialect 'octave' (Octave's mu ** (10 x fraction) hedges); "
                     "MATLAB itself has no hedges, and .3 (mu^3) is not fuzzylite's 'extremely'")
        negated = ("not",) if code < 0 else ()
        if hedges == ("any",):
            return ir.Proposition(var.name, None, negated + hedges, span)
        if not 1 <= index <= len(var.terms):
            raise FzError(f"rule code {code_text}: '{var.name}' has {len(var.terms)} term(s)",
                          span)
        return ir.Proposition(var.name, var.terms[index - 1].name, negated + hedges, span)

    def _octave_drastic(self, conn: float) -> bool:
        norm = self.sysd.get("AndMethod" if conn == 1.0 else "OrMethod")
        return norm is not None and unquote(norm) in ("drastic_product", "drastic_sum")

    def _octave_proposition(self, var: ir.InputVariable | ir.OutputVariable, code: float,
                            code_text: str, span: Span, consequent: bool
                            ) -> ir.Proposition | None:
        # get_mf_index_and_hedge.m: index fix(|code|), exponent round(100 * fraction) / 10
        magnitude = abs(code)
        index = math.trunc(magnitude)
        if index == 0:
            return None  # Octave ignores the fraction of a 0 code
        tenths = round(100 * (magnitude - index))
        negated = ("not",) if code < 0 else ()
        sugeno = isinstance(var, ir.OutputVariable) and var.defuzzifier is not None and \
            var.defuzzifier.kind in ("weighted_average", "weighted_sum")
        if consequent and not sugeno and (tenths not in (0, 10) or negated):
            raise FzError(
                f"rule code {code_text} for '{var.name}': Octave applies a Mamdani consequent's "
                "hedge or 'not' to the output membership function, the IR to the rule's degree",
                span, hint="use the hedge on the inputs, or define the hedged output term")
        hedges = _octave_hedge(tenths, root=consequent)
        if not 1 <= index <= len(var.terms):
            raise FzError(f"rule code {code_text}: '{var.name}' has {len(var.terms)} term(s)",
                          span)
        term = var.terms[index - 1]
        if consequent and sugeno:
            # Octave joins rules of equal output value, the IR rules of the same term: point
            # every rule at the first term of the same parameters
            term = next(t for t in var.terms if (t.kind, t.params) == (term.kind, term.params))
        return ir.Proposition(var.name, term.name, negated + hedges, span)


def _octave_hedge(tenths: int, root: bool) -> tuple[str, ...]:
    """The IR hedges of Octave's exponent ``tenths / 10`` on a membership (``mu ** h``), or
    with ``root`` on a Sugeno firing strength (``w ** (1 / h)``)."""
    if tenths in (0, 10):
        return ()
    named = {5: ("very",), 20: ("somewhat",), 40: ("somewhat", "somewhat")} if root else \
        {5: ("somewhat",), 20: ("very",), 40: ("very", "very")}
    if tenths in named:
        return named[tenths]
    return (power_hedge_name("root" if root else "pow", tenths),)


def _octave_default(kind: str, lo: float, hi: float) -> float:
    """What Octave's defuzz gives when nothing fired: NaN (0/0) for the centroid and weighted
    methods; som/lom/mom treat every sample as a maximum."""
    return {"smallest_of_maximum": lo, "largest_of_maximum": hi,
            "mean_of_maximum": (lo + hi) / 2.0}.get(kind, math.nan)


def _split_hedged(rules: list[ir.Rule]) -> list[ir.Rule]:
    """One rule per consequent where consequents are hedged: Octave hedges each output's copy
    of the firing strength; the IR passes a hedged degree on to the next consequent."""
    out: list[ir.Rule] = []
    for r in rules:
        if len(r.consequents) > 1 and any(c.hedges for c in r.consequents):
            out += [ir.Rule(r.antecedent, (c,), r.weight, r.enabled, r.span)
                    for c in r.consequents]
        else:
            out.append(r)
    return out
