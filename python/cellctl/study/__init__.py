"""Robustness studies: Monte Carlo over a cell's uncertainties, on threads or on Ray.

A :class:`Study` is a base scenario (the contact benchmark's cell), distributions over its
uncertain inputs (CAD error of the contact surface, robot-base / part-pose error, stiffness, link
profile and latency, sensor noise and bias, payload mass) and over controller settings. ``run``
draws each trial's inputs reproducibly from the study's seed, runs the trials on ``threads`` or
``ray``, streams the rows to Parquet as they arrive (a killed study resumes) and summarises them:
failure probabilities with confidence intervals, metric distributions, which inputs matter.
:func:`tune` picks the settings that make failure rarest within a cycle-time budget.

Front end: ``python -m cellctl.study SPEC.toml [--trials N] [--ray [ADDRESS]] [--out DIR]``.
Ray, pyarrow and matplotlib are optional dependencies (``pip install ray pyarrow matplotlib``).
"""

from . import dist
from .core import Results, Study, failure, ray_session
from .dist import Choice, Fixed, LogUniform, Normal, Uniform
from .summary import markdown, summarise, wilson
from .trial import contact_trial
from .tune import tune

__all__ = [
    "Study", "Results", "tune", "contact_trial", "summarise", "markdown", "wilson", "failure",
    "ray_session", "dist", "Fixed", "Uniform", "LogUniform", "Normal", "Choice",
]
