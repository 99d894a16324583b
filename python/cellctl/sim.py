"""Closed-loop experiments on the simulated cell: the paper's hammer, free, offset, stiff-wall."""

from ._native import Result, experiment, sweep

__all__ = ["experiment", "sweep", "Result"]
