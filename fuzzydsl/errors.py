"""The one error type of fuzzydsl: a message with a place in a file, rendered like a compiler."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Span:
    """A place in a source file (1-based line and column); ``file`` may be ``"<string>"``."""

    file: str = "<string>"
    line: int = 0
    column: int = 0

    def __str__(self) -> str:
        if self.line <= 0:
            return self.file
        return f"{self.file}:{self.line}:{self.column}"


class FzError(Exception):
    """A user-facing error: bad input, unsupported construct, failed check.

    Rendered as ``FILE:LINE:COL: error: message`` (plus an optional hint and source context).
    The CLI turns it into exit code 1 and never shows a traceback.
    """

    severity = "error"

    def __init__(
        self,
        message: str,
        span: Span | None = None,
        hint: str | None = None,
        context: str | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.span = span
        self.hint = hint
        self.context = context

    def render(self) -> str:
        where = f"{self.span}: " if self.span is not None else ""
        text = f"{where}{self.severity}: {self.message}"
        if self.context:
            text += "\n" + self.context.rstrip("\n")
        if self.hint:
            text += f"\n  hint: {self.hint}"
        return text

    def __str__(self) -> str:
        return self.render()


class FzWarning(FzError, UserWarning):
    """A diagnostic that does not stop a file from loading (``FILE:LINE:COL: warning: ...``):
    something legal that is most likely not what was meant. Also a Python warning category:
    readers that accept input with a change (a renamed duplicate MF) issue it with
    :func:`warn`."""

    severity = "warning"


class FzErrors(FzError):
    """Several errors found in one pass, reported together."""

    def __init__(self, errors: list[FzError]) -> None:
        self.errors = list(errors)
        first = self.errors[0] if self.errors else FzError("unknown error")
        super().__init__(first.message, first.span, first.hint, first.context)

    def render(self) -> str:
        return "\n".join(e.render() for e in self.errors)


def warn(message: str, span: Span | None = None, hint: str | None = None) -> None:
    """Issue an :class:`FzWarning` as a Python warning (the CLI prints it as
    ``FILE:LINE:COL: warning: ...``)."""
    import warnings

    warnings.warn(FzWarning(message, span, hint), stacklevel=2)
