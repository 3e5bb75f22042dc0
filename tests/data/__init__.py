"""Tests of pvhdet.data."""
