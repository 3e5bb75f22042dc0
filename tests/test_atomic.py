"""Atomic writes (pvhdet.atomic): complete-or-absent files, readable like ordinary files."""

from __future__ import annotations

import os

import numpy as np
import pytest

from pvhdet.atomic import atomic_path, remove_temporaries, write_bytes_atomic
from pvhdet.data.masks import write_mask_atomic


def test_written_files_get_the_mode_an_ordinary_file_gets(tmp_path):
    (tmp_path / "ordinary").write_bytes(b"x")
    expected = os.stat(tmp_path / "ordinary").st_mode & 0o777  # what the umask gives
    write_bytes_atomic(tmp_path / "a.bin", b"data")
    write_mask_atomic(tmp_path / "m.png", np.zeros((4, 6), np.uint8))
    assert os.stat(tmp_path / "a.bin").st_mode & 0o777 == expected
    assert os.stat(tmp_path / "m.png").st_mode & 0o777 == expected
    assert (tmp_path / "a.bin").read_bytes() == b"data"


def test_a_failed_write_leaves_neither_the_file_nor_a_temporary(tmp_path):
    with pytest.raises(RuntimeError, match="disk on fire"), atomic_path(tmp_path / "sub" / "f.json") as tmp:
        tmp.write_text("{half")
        raise RuntimeError("disk on fire")
    assert list((tmp_path / "sub").iterdir()) == []


def test_an_earlier_file_survives_until_the_new_one_is_complete(tmp_path):
    target = tmp_path / "f.txt"
    target.write_text("old")
    with atomic_path(target) as tmp:
        tmp.write_text("new")
        assert target.read_text() == "old"
    assert target.read_text() == "new"


def test_remove_temporaries_removes_only_temporaries(tmp_path):
    (tmp_path / "d").mkdir()
    keep = [tmp_path / "a.png", tmp_path / "d" / "b.png", tmp_path / "notes.tmp"]  # not hidden: not ours
    drop = [tmp_path / ".a.png.12.ab.tmp", tmp_path / "d" / ".b.png.7.cd.tmp"]
    for p in keep + drop:
        p.write_bytes(b"")
    remove_temporaries(tmp_path)
    assert not drop[0].exists() and drop[1].exists()
    remove_temporaries(tmp_path, recursive=True)
    assert not drop[1].exists() and all(p.exists() for p in keep)
