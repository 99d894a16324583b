"""Distributions of a study's inputs, and how they are written in a study's TOML file.

In TOML an input is a plain value (fixed) or a one-key table naming its distribution::

    cad_error_mm = { uniform = [0.0, 10.0] }
    stiffness_n_per_m = { loguniform = [1e3, 1e6] }
    payload_mass_kg = { normal = [0.03, 0.005], min = 0.005 }
    link = { choice = ["stream-1khz", "rt-4ms"], weights = [3, 1] }

``min``/``max`` clip a normal's draws (a mass or a noise cannot be negative).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Optional, Sequence

import numpy as np


class Dist:
    """One input's distribution: ``sample(rng)`` draws a value from a NumPy ``Generator``."""

    varied = True

    def sample(self, rng: np.random.Generator) -> Any:  # pragma: no cover - interface
        raise NotImplementedError

    def to_spec(self) -> Any:  # pragma: no cover - interface
        raise NotImplementedError


@dataclass(frozen=True)
class Fixed(Dist):
    value: Any
    varied = False

    def sample(self, rng):
        return self.value

    def to_spec(self):
        return self.value


@dataclass(frozen=True)
class Uniform(Dist):
    low: float
    high: float

    def sample(self, rng):
        return float(self.low + (self.high - self.low) * rng.random())

    def to_spec(self):
        return {"uniform": [self.low, self.high]}


@dataclass(frozen=True)
class LogUniform(Dist):
    low: float
    high: float

    def sample(self, rng):
        lo, hi = math.log(self.low), math.log(self.high)
        return float(math.exp(lo + (hi - lo) * rng.random()))

    def to_spec(self):
        return {"loguniform": [self.low, self.high]}


@dataclass(frozen=True)
class Normal(Dist):
    mean: float
    sd: float
    min: Optional[float] = None
    max: Optional[float] = None

    def sample(self, rng):
        v = float(self.mean + self.sd * rng.standard_normal())
        if self.min is not None:
            v = max(v, self.min)
        if self.max is not None:
            v = min(v, self.max)
        return v

    def to_spec(self):
        d: dict = {"normal": [self.mean, self.sd]}
        if self.min is not None:
            d["min"] = self.min
        if self.max is not None:
            d["max"] = self.max
        return d


@dataclass(frozen=True)
class Choice(Dist):
    values: Sequence[Any]
    weights: Optional[Sequence[float]] = field(default=None)

    def sample(self, rng):
        u = rng.random()
        w = np.asarray(self.weights if self.weights is not None else [1.0] * len(self.values), float)
        cdf = np.cumsum(w / w.sum())
        i = int(np.searchsorted(cdf, u, side="right"))
        return self.values[min(i, len(self.values) - 1)]

    def to_spec(self):
        d: dict = {"choice": list(self.values)}
        if self.weights is not None:
            d["weights"] = list(self.weights)
        return d


def _pair(where: str, kind: str, v: Any) -> tuple:
    if not (isinstance(v, (list, tuple)) and len(v) == 2 and all(isinstance(x, (int, float)) for x in v)):
        raise ValueError(f"{where}: `{kind}` expects two numbers, got {v!r}")
    a, b = float(v[0]), float(v[1])
    if not (math.isfinite(a) and math.isfinite(b)):
        raise ValueError(f"{where}: `{kind}` expects finite numbers, got {v!r}")
    return a, b


def parse(where: str, spec: Any) -> Dist:
    """A distribution from its TOML form; ``where`` names the input in errors."""
    if isinstance(spec, Dist):
        return spec
    if not isinstance(spec, dict):
        return Fixed(spec)
    kinds = [k for k in ("uniform", "loguniform", "normal", "choice") if k in spec]
    extra = set(spec) - {"uniform", "loguniform", "normal", "choice", "min", "max", "weights"}
    if len(kinds) != 1 or extra:
        raise ValueError(
            f"{where}: expected one of uniform, loguniform, normal, choice "
            f"(with min/max for normal, weights for choice), got keys {sorted(spec)}"
        )
    kind = kinds[0]
    if kind == "choice":
        values = spec["choice"]
        if not isinstance(values, list) or not values:
            raise ValueError(f"{where}: `choice` expects a non-empty list, got {values!r}")
        weights = spec.get("weights")
        if weights is not None and (
            len(weights) != len(values) or any(not (float(w) >= 0) for w in weights) or sum(weights) <= 0
        ):
            raise ValueError(f"{where}: `weights` expects {len(values)} weights >= 0, not all 0, got {weights!r}")
        return Choice(tuple(values), tuple(float(w) for w in weights) if weights is not None else None)
    lo, hi = _pair(where, kind, spec[kind])
    if kind == "uniform":
        if hi < lo:
            raise ValueError(f"{where}: uniform [{lo}, {hi}] has high < low")
        return Uniform(lo, hi)
    if kind == "loguniform":
        if not (0 < lo <= hi):
            raise ValueError(f"{where}: loguniform [{lo}, {hi}] expects 0 < low <= high")
        return LogUniform(lo, hi)
    if hi < 0:
        raise ValueError(f"{where}: normal [{lo}, {hi}] has a negative standard deviation")
    mn, mx = spec.get("min"), spec.get("max")
    return Normal(lo, hi, None if mn is None else float(mn), None if mx is None else float(mx))


__all__ = ["Dist", "Fixed", "Uniform", "LogUniform", "Normal", "Choice", "parse"]
