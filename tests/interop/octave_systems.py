"""Random ``.fis`` systems that Octave's fuzzy-logic-toolkit 0.4.6 accepts: Mamdani and Sugeno,
every membership function type it has, hedged and negated rule codes, weights, and every
AND/OR/implication/aggregation method it ships (within what the ``octave`` dialect reads:
no bisector, no hedged Mamdani consequents, drastic norms on at most two antecedents)."""

from __future__ import annotations

import numpy as np

MF_TYPES = ("trimf", "trapmf", "gaussmf", "gauss2mf", "gbellmf", "sigmf", "dsigmf", "psigmf",
            "pimf", "smf", "zmf")
AND = ("min", "prod", "algebraic_product", "bounded_difference", "einstein_product",
       "hamacher_product", "drastic_product")
OR = ("max", "sum", "algebraic_sum", "bounded_sum", "einstein_sum", "hamacher_sum",
      "drastic_sum")
IMP = ("min", "prod", "algebraic_product", "bounded_difference", "einstein_product",
       "hamacher_product")
AGG = ("max", "sum", "algebraic_sum", "bounded_sum", "einstein_sum", "hamacher_sum")
# hedge fractions of a rule code: none, .05 (mu^0.5), .1 (mu^1), .15, .2, .25, .3, .4
HEDGE_FRACTIONS = ("", ".05", ".1", ".15", ".2", ".25", ".3", ".4")


def _mf(rng: np.random.Generator, lo: float, hi: float, mtype: str) -> list[float]:
    w = hi - lo

    def pts(n: int) -> list[float]:
        while True:
            p = sorted(rng.uniform(lo - 0.2 * w, hi + 0.2 * w, n))
            if all(b - a > 1e-3 * w for a, b in zip(p, p[1:], strict=False)):
                return [round(x, 4) for x in p]

    def pos() -> float:
        return round(float(rng.uniform(0.05, 0.5) * w), 4)

    def slope() -> float:
        return round(float(rng.choice([-1, 1]) * rng.uniform(2, 20) / w), 4)

    c = lambda: round(float(rng.uniform(lo, hi)), 4)  # noqa: E731
    if mtype == "trimf":
        return pts(3)
    if mtype in ("trapmf", "pimf"):
        return pts(4)
    if mtype in ("smf", "zmf"):
        return pts(2)
    if mtype == "gaussmf":
        return [pos(), c()]
    if mtype == "gauss2mf":
        a, b = sorted([c(), c()])
        return [pos(), a, pos(), b]
    if mtype == "gbellmf":
        return [pos(), float(rng.integers(1, 4)), c()]
    if mtype == "sigmf":
        return [slope(), c()]
    if mtype in ("dsigmf", "psigmf"):
        a, b = sorted([c(), c()])
        s1 = abs(slope())
        return [s1, a, s1 if mtype == "dsigmf" else -s1, b]
    raise ValueError(mtype)


def _num(x: float) -> str:
    return repr(float(x))


def random_fis(rng: np.random.Generator, name: str) -> tuple[str, list[tuple[float, float]]]:
    """A random Octave-valid ``.fis`` text and its input ranges."""
    sugeno = bool(rng.integers(0, 2))
    n_in = int(rng.integers(1, 4))
    n_out = int(rng.integers(1, 3))
    ranges = []
    lines = []
    n_mfs_in = []
    for i in range(n_in):
        lo = round(float(rng.uniform(-10, 10)), 3)
        hi = round(lo + float(rng.uniform(1, 20)), 3)
        ranges.append((lo, hi))
        k = int(rng.integers(2, 5))
        n_mfs_in.append(k)
        lines += ["", f"[Input{i + 1}]", f"Name='in{i + 1}'", f"Range=[{lo} {hi}]", f"NumMFs={k}"]
        for j in range(k):
            mtype = str(rng.choice(MF_TYPES))
            params = " ".join(_num(p) for p in _mf(rng, lo, hi, mtype))
            lines.append(f"MF{j + 1}='mf{j + 1}':'{mtype}',[{params}]")
    n_mfs_out = []
    for o in range(n_out):
        lo = round(float(rng.uniform(-10, 10)), 3)
        hi = round(lo + float(rng.uniform(1, 20)), 3)
        k = int(rng.integers(2, 5))
        n_mfs_out.append(k)
        lines += ["", f"[Output{o + 1}]", f"Name='out{o + 1}'", f"Range=[{lo} {hi}]",
                  f"NumMFs={k}"]
        for j in range(k):
            if sugeno:
                if rng.integers(0, 2):
                    coef = [round(float(rng.uniform(-2, 2)), 3) for _ in range(n_in + 1)]
                    lines.append(f"MF{j + 1}='o{j + 1}':'linear',[{' '.join(map(_num, coef))}]")
                else:
                    lines.append(f"MF{j + 1}='o{j + 1}':'constant',"
                                 f"[{round(float(rng.uniform(lo, hi)), 3)}]")
            else:
                mtype = str(rng.choice(MF_TYPES))
                params = " ".join(_num(p) for p in _mf(rng, lo, hi, mtype))
                lines.append(f"MF{j + 1}='o{j + 1}':'{mtype}',[{params}]")
    and_m, or_m = str(rng.choice(AND)), str(rng.choice(OR))
    rules = []
    for _ in range(int(rng.integers(2, 8))):
        conn = int(rng.integers(1, 3))
        drastic = (and_m if conn == 1 else or_m).startswith("drastic")
        codes = []
        for k in n_mfs_in:
            if rng.random() < 0.25:
                codes.append("0")
                continue
            code = f"{int(rng.integers(1, k + 1))}{rng.choice(HEDGE_FRACTIONS)}"
            codes.append(("-" if rng.random() < 0.2 else "") + code)
        if all(c == "0" for c in codes):
            codes[0] = "1"
        if drastic:  # Octave's n-ary drastic norms are not folds: at most two antecedents
            keep = [i for i, c in enumerate(codes) if c != "0"][:2]
            codes = [c if i in keep else "0" for i, c in enumerate(codes)]
        outs = []
        for k in n_mfs_out:
            code = str(int(rng.integers(1, k + 1)))
            if sugeno and rng.random() < 0.3:
                code = ("-" if rng.random() < 0.3 else "") + code + str(
                    rng.choice(HEDGE_FRACTIONS[1:]))
            outs.append(code)
        weight = 1.0 if rng.random() < 0.5 else round(float(rng.uniform(0.1, 1.0)), 3)
        rules.append(f"{' '.join(codes)}, {' '.join(outs)} ({weight}) : {conn}")
    defuzz = str(rng.choice(["wtaver", "wtsum"] if sugeno else ["centroid", "som", "lom", "mom"]))
    head = ["[System]", f"Name='{name}'", f"Type='{'sugeno' if sugeno else 'mamdani'}'",
            "Version=2.0", f"NumInputs={n_in}", f"NumOutputs={n_out}", f"NumRules={len(rules)}",
            f"AndMethod='{and_m}'", f"OrMethod='{or_m}'",
            f"ImpMethod='{rng.choice(IMP)}'",
            # Octave's binary hamacher_sum (Sugeno joins) is 0/0 at (1, 1): a warned difference
            f"AggMethod='{rng.choice(AGG[:-1] if sugeno else AGG)}'",
            f"DefuzzMethod='{defuzz}'"]
    return "\n".join(head + lines + ["", "[Rules]"] + rules) + "\n", ranges


def random_inputs(rng: np.random.Generator, ranges: list[tuple[float, float]], n: int
                  ) -> np.ndarray:
    return np.column_stack([np.round(rng.uniform(lo, hi, n), 6) for lo, hi in ranges])
