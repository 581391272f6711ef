"""SIGINT and SIGTERM recorded while a block runs, to be acted on where the work is whole
(integrate._Stop: between calls of the generated step; sweep._SweepStop: passed on to
the sweep's worker processes too). A module of its own, without numba, so that importing
sphbench.sweep stays light."""
from __future__ import annotations

import signal
import threading


class SignalStop:
    """While entered (in the main thread), SIGINT and SIGTERM only record the signal
    (``signal``, its ``name``); the handlers before are restored on exit. Subclasses act
    on a signal in ``_handle`` besides recording it."""

    def __init__(self):
        self.signal = None
        self._old = {}

    @property
    def name(self) -> str:
        return signal.Signals(self.signal).name if self.signal else ""

    def _handle(self, signum, frame):
        self.signal = signum

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for s in (signal.SIGINT, signal.SIGTERM):
                self._old[s] = signal.signal(s, self._handle)
        return self

    def __exit__(self, *exc):
        for s, h in self._old.items():
            signal.signal(s, h)
        return False
