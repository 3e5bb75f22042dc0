"""Tests of pvhdet.models."""
