"""Reproductions of the papers' examples, one module per paper section of the report.

Each module exposes ``reproduce(out_dir, progress=silent_progress, quick=False) -> Section``: it
computes its results, writes its figures (PNG) into ``out_dir`` and returns a :class:`Section`
that the report assembles into ``index.html`` and ``results.json`` (sections with the same key
are deep-merged). ``progress(description, total)`` returns a context manager whose
``advance(k=1)`` reports progress (a rich progress bar in the CLI, silent in tests). ``quick``
asks for coarse settings that finish in a few seconds (used by the tests); the full run is what
the README's main command produces.

Modules, in report order: ``robots`` (built-in robots and their measures), ``english_maciejewski``
(EM section V), ``paredis_khosla`` (PK sections 2-4.1), ``paredis_khosla_task`` (PK 4.2-4.3).
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass, field
from typing import Any


@dataclass
class Comparison:
    """One number of a paper set beside ours."""

    quantity: str
    paper: float | str | None
    ours: float | str | None
    note: str = ""

    @property
    def ratio(self) -> float | None:
        try:
            return float(self.ours) / float(self.paper)  # type: ignore[arg-type]
        except (TypeError, ValueError, ZeroDivisionError):
            return None


@dataclass
class Section:
    """A section of the reproduction report."""

    key: str  # the results.json key, e.g. "english_maciejewski"
    title: str
    paper_example: str  # what the paper shows, in a few sentences (HTML allowed)
    html: str  # body: tables, <img src="figure.png"> tags, text
    results: dict[str, Any]  # merged into results.json under `key`
    figures: list[str] = field(default_factory=list)  # PNG file names written into out_dir
    comparisons: list[Comparison] = field(default_factory=list)
    command: str = "faultkin reproduce all"  # the command that regenerates this section


class _Silent:
    def advance(self, k: int = 1) -> None:
        pass


@contextlib.contextmanager
def silent_progress(description: str, total: int | None = None):
    """A progress reporter that reports nothing (for tests and library use)."""
    yield _Silent()
