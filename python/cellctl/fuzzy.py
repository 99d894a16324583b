"""Fuzzy-PI and PI controllers (one axis) and control surfaces."""

from ._native import PI, FuzzyPI, surface

__all__ = ["FuzzyPI", "PI", "surface"]
