"""All C naming of the C backend in one place.

Names from rule files reach the generated C only through this module: they are validated
(plain identifiers only), checked against the C keyword and reserved-name tables, mangled with
a trailing ``_`` on clashes, and de-duplicated after mangling. Templates never build
identifiers; they receive the ones made here.

The generated header only ever uses user names inside composed identifiers
(``PREFIX_IN_NAME``, ``prefix_eval``); every local variable is numbered (``w3``, ``m0_2``), so a
variable called ``return`` or ``main`` cannot reach the C grammar.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from fuzzydsl.errors import FzError, Span
from fuzzydsl.ir.names import is_identifier, snake

# C89..C23 keywords (C23 adds bool/true/false/... as keywords).
C_KEYWORDS: frozenset[str] = frozenset(
    """
    auto break case char const continue default do double else enum extern float for goto if
    inline int long register restrict return short signed sizeof static struct switch typedef
    union unsigned void volatile while _Alignas _Alignof _Atomic _Bool _Complex _Generic
    _Imaginary _Noreturn _Static_assert _Thread_local alignas alignof bool constexpr false
    nullptr static_assert thread_local true typeof typeof_unqual _BitInt _Decimal32 _Decimal64
    _Decimal128 asm fortran
    """.split()
)

# Names of the headers we include (math.h, stdint.h, stddef.h) and of the C runtime that a
# prefix must not shadow, plus C++ keywords so the header stays usable from C++.
C_RESERVED: frozenset[str] = frozenset(
    """
    main errno assert NULL offsetof size_t ptrdiff_t wchar_t max_align_t int8_t int16_t int32_t
    int64_t uint8_t uint16_t uint32_t uint64_t intptr_t uintptr_t intmax_t uintmax_t float_t
    double_t NAN INFINITY HUGE_VAL HUGE_VALF HUGE_VALL isnan isinf isfinite isnormal signbit
    fpclassify math_errhandling abs labs fabs fabsf sqrt sqrtf exp expf log logf pow powf cos
    cosf sin sinf tan tanf fmin fmax fmod floor ceil round exit abort malloc free printf
    class namespace template this new delete operator private public protected virtual friend
    mutable explicit export using try catch throw typename typeid and or not xor bitand bitor
    compl and_eq or_eq not_eq xor_eq
    """.split()
)

# Function-name patterns the C standard reserves for the library (7.31): our functions are
# ``prefix_eval`` etc., so the prefix must not start one. (The macro-name patterns such as
# ``E[0-9A-Z]*`` only matter for macros exactly equal to a library one, which composed names
# like ``ENGINE_N_INPUTS`` never are.)
_RESERVED_PATTERNS: tuple[re.Pattern[str], ...] = (
    re.compile(r"(is|to|str|mem|wcs)[a-z]|(cr|atomic|memory|cnd|mtx|thrd|tss)_[a-z]"),
)

# Longest prefix accepted. C99 only promises 31 significant characters of external names;
# every toolchain we target keeps far more, so this only stops absurd names.
MAX_PREFIX = 48


def check_identifier(name: str, what: str, span: Span | None = None) -> str:
    """``name`` unchanged if it is a plain identifier, else an :class:`FzError`."""
    if not isinstance(name, str) or not is_identifier(name):
        raise FzError(
            f"{what} {name!r} is not a plain identifier and cannot become a C name",
            span,
            hint="names must match [A-Za-z_][A-Za-z0-9_]*",
        )
    return name


def mangle(name: str) -> str:
    """A safe C identifier for ``name``: a leading underscore (reserved at file scope) becomes
    ``u_``, names in a reserved library pattern (``isfoo``, ``strfoo`` ...) get ``fz_`` in
    front, keywords and reserved names a trailing ``_`` (checked upper-cased as well, since
    the upper-cased prefix names the macros)."""
    if name.startswith("_"):
        name = "u" + name
    if any(p.match(name) for p in _RESERVED_PATTERNS):
        name = "fz_" + name
    while name in C_KEYWORDS or name in C_RESERVED or name.upper() in C_RESERVED:
        name += "_"
    return name


def _why_reserved(name: str) -> str:
    if name.startswith("_"):
        return "a leading '_' is reserved at file scope"
    if any(p.match(name) for p in _RESERVED_PATTERNS):
        return "the C library reserves function names starting like this"
    return "a C keyword or a library name"


def c_prefix(system_name: str, prefix: str | None = None, span: Span | None = None) -> str:
    """The lower-case prefix of every generated name.

    ``prefix`` (from ``--prefix``) is used exactly as given once validated, and refused (with
    the safe spelling as a hint) where it would make reserved names; otherwise the system name
    in snake case, mangled so that ``prefix_eval`` etc. are never reserved.
    """
    if prefix is not None:
        base = check_identifier(prefix, "prefix")
        safe = mangle(base)
        if safe != base:  # an explicit prefix is used as given or refused, never rewritten
            raise FzError(
                f"--prefix {base!r} would make reserved C names ({_why_reserved(base)})",
                Span("<command line>"),
                hint=f"choose another prefix, e.g. --prefix {safe}")
    else:
        base = snake(check_identifier(system_name, "system name", span))
    if len(base) > MAX_PREFIX:
        raise FzError(
            f"prefix {base!r} is longer than {MAX_PREFIX} characters",
            span,
            hint="pass a shorter one with --prefix",
        )
    return mangle(base)


def macro_part(name: str) -> str:
    """The upper-case form of a variable name used inside index macros."""
    return name.upper()


def unique_macro_parts(names: list[str] | tuple[str, ...]) -> list[str]:
    """Upper-cased macro parts for ``names``, de-duplicated after mangling.

    Names that collide once upper-cased (``speed`` and ``Speed``) get ``_2``, ``_3`` ... in
    declaration order; the first keeps its plain form.
    """
    seen: set[str] = set()
    out: list[str] = []
    for name in names:
        base = macro_part(name)
        candidate, n = base, 1
        while candidate in seen:
            n += 1
            candidate = f"{base}_{n}"
        seen.add(candidate)
        out.append(candidate)
    return out


@dataclass(frozen=True)
class Names:
    """Every identifier a header defines, derived from one prefix."""

    prefix: str

    @property
    def upper(self) -> str:
        return self.prefix.upper()

    @property
    def guard(self) -> str:
        """Include guard; namespaced so it cannot clash with a system header's guard."""
        return f"FUZZYDSL_{self.upper}_H"

    @property
    def real(self) -> str:
        return f"{self.prefix}_real"

    @property
    def eval(self) -> str:
        return f"{self.prefix}_eval"

    @property
    def eval_batch(self) -> str:
        return f"{self.prefix}_eval_batch"

    @property
    def state(self) -> str:
        return f"{self.prefix}_state"

    @property
    def init(self) -> str:
        return f"{self.prefix}_init"

    @property
    def n_inputs(self) -> str:
        return f"{self.upper}_N_INPUTS"

    @property
    def n_outputs(self) -> str:
        return f"{self.upper}_N_OUTPUTS"

    @property
    def implementation(self) -> str:
        """Macro a user defines in one .c file before including the header (stb style)."""
        return f"{self.upper}_IMPLEMENTATION"

    @property
    def format_version(self) -> str:
        return f"{self.upper}_FORMAT_VERSION"

    def helper(self, what: str) -> str:
        """A file-local helper function (``prefix_fz_what``), e.g. a membership function."""
        return f"{self.prefix}_fz_{what}"

    def input_macro(self, part: str) -> str:
        return f"{self.upper}_IN_{part}"

    def output_macro(self, part: str) -> str:
        return f"{self.upper}_OUT_{part}"
