"""Progress of the long experiments (``table-v``, ``path-suite``, ``shape-selection``,
``orientation-coupling --model plant``) on stderr.

On a terminal: one tqdm bar over every plant step the experiment will take (rate, elapsed and
remaining time), with the current run (``dual-loop / flc / 100g@20:10``) beside it. Not on a
terminal (CI logs, a pipe): no bar, one ``running LABEL ...`` line per run instead, which reads
well in a log. ``--no-progress`` silences both. The experiment's results go to stdout and are the
same either way.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import IO, Any

#: ``run_path_following`` reports its steps in packets of this many (the bar's cost stays far
#: below one plant step).
STEP_PACKET = 50


def add_argument(parser: Any) -> None:
    """The ``--no-progress`` option."""
    parser.add_argument("--no-progress", action="store_true",
                        help="no progress bar or progress lines on stderr")


def is_terminal(stream: IO[str]) -> bool:
    """Whether ``stream`` is an interactive terminal."""
    isatty = getattr(stream, "isatty", None)
    try:
        return bool(isatty and isatty())
    except ValueError:  # a closed stream
        return False


class Progress:
    """A bar over ``total`` plant steps (on a terminal), run lines (elsewhere) or nothing
    (``enabled=False``). Use as a context manager; :meth:`run` names the next run,
    :meth:`steps` is the callback ``run_path_following(progress=...)`` takes."""

    def __init__(self, total: int, desc: str, enabled: bool = True,
                 stream: IO[str] | None = None, unit: str = "step") -> None:
        self.stream = stream if stream is not None else sys.stderr
        tty = is_terminal(self.stream)
        self.lines = enabled and not tty
        self.bar: Any = None
        if enabled and tty:
            from tqdm import tqdm

            self.bar = tqdm(total=int(total), desc=desc, unit=unit, unit_scale=unit == "step",
                            file=self.stream, dynamic_ncols=True, mininterval=0.5,
                            smoothing=0.05)

    def run(self, label: str) -> None:
        """Announce the next run."""
        if self.bar is not None:
            self.bar.set_postfix_str(label, refresh=True)
        elif self.lines:
            print(f"  running {label} ...", file=self.stream, flush=True)

    def note(self, text: str) -> None:
        """A message for the user that is not progress (e.g. a workspace check): always
        shown, above the bar if there is one."""
        if self.bar is not None:
            self.bar.write(text, file=self.stream)
        else:
            print(text, file=self.stream, flush=True)

    def set_total(self, total: int) -> None:
        """The number of steps, when it is known only once the work is planned."""
        if self.bar is not None:
            self.bar.total = int(total)
            self.bar.refresh()

    @property
    def steps(self) -> Callable[[int], None] | None:
        """The step callback (None when there is no bar: nothing to count)."""
        return self.bar.update if self.bar is not None else None

    def close(self) -> None:
        """Finish the bar."""
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
