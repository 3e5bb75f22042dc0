"""Tests of pvhdet.commands."""
