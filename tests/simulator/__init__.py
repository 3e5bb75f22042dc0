"""Tests of pvhdet.simulator."""
