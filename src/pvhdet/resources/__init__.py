"""Packaged data the package needs at run time: the real Wildtrack and MultiviewX calibrations and
Wildtrack's annotated positions (sources and citations: ATTRIBUTION.md)."""
