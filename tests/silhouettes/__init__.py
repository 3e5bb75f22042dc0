"""Tests of pvhdet.silhouettes."""
