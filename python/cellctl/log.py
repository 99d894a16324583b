"""Recorded runs (MCAP) as arrays. For everything else in a log, use the ``mcap`` package."""

from ._native import read_log as _read_log


def read(path):
    """Returns a dict: ``t``, ``wrench`` (N×6), ``correction`` (N×6), ``setpoint``, ``contact_time_s``,
    ``faults``, ``messages``, ``damage``. A log cut short (a run killed while recording) is read up to
    its last complete chunk; ``damage`` then says how many bytes were lost and the time of the last
    message read (it is ``None`` for a complete file)."""
    return _read_log(str(path))


__all__ = ["read"]
