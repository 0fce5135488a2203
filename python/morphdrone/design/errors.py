"""Errors of the design layer: every message names the offending field and what is allowed."""

from __future__ import annotations


class DesignError(ValueError):
    """An invalid design: out of range, unknown catalog entry, wrong type, unknown key, ..."""


class CatalogError(DesignError):
    """An invalid catalog file: missing or unknown field, bad value, duplicate name."""
