"""Wall-clock timing of a block of code: ``with timed() as clock: ...; clock.seconds``."""

from __future__ import annotations

import time
from types import TracebackType

__all__ = ["Timer", "timed"]


class Timer:
    """Wall time of a ``with`` block, seconds (:func:`time.perf_counter`).

    ``seconds`` is the time since the block began while it runs, and its whole duration once
    it has ended (also when it ended by an exception).
    """

    def __init__(self) -> None:
        self._began: float | None = None
        self._ended: float | None = None

    def __enter__(self) -> Timer:
        self._began = time.perf_counter()
        self._ended = None
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self._ended = time.perf_counter()

    @property
    def seconds(self) -> float:
        """Elapsed wall time, seconds."""
        if self._began is None:
            raise RuntimeError("the timer has not been started: use it as `with timed() as t:`")
        end = time.perf_counter() if self._ended is None else self._ended
        return end - self._began

    def __repr__(self) -> str:
        state = "running" if self._ended is None else "done"
        return f"Timer({state}, {self.seconds:.6f} s)" if self._began is not None else "Timer()"


def timed() -> Timer:
    """A :class:`Timer` to use as a context manager.

    Examples
    --------
    >>> with timed() as clock:
    ...     total = sum(range(1000))
    >>> clock.seconds >= 0.0
    True
    """
    return Timer()
