"""Tests of pvhdet.geometry."""
