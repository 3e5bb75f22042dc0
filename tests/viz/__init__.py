"""Tests of pvhdet.viz."""
