"""Tests of pvhdet.metrics."""
