"""Tests of pvhdet.conf."""
