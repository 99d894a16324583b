"""Fuzzy-PI and PI controllers (one axis), the 6-axis wrench controller, control surfaces."""

from ._native import PI, FuzzyPI, WrenchController, surface

__all__ = ["FuzzyPI", "PI", "WrenchController", "surface"]
