"""Tests of pvhdet.tracking."""
