"""The tree a fresh clone gets: every link resolves, the project config tree is a config tree."""

from __future__ import annotations

import os
import subprocess

from tests.helpers import REPO


def tracked_paths() -> list[str]:
    return subprocess.run(["git", "ls-files"], capture_output=True, text=True, check=True, cwd=REPO).stdout.splitlines()


def test_no_link_points_nowhere():
    broken = [p for p in tracked_paths() if os.path.islink(REPO / p) and not (REPO / p).exists()]
    for folder, dirs, files in os.walk(REPO):
        dirs[:] = [d for d in dirs if d not in (".git", ".venv", "data", "outputs", "multirun")]
        broken += [
            os.path.join(folder, n) for n in dirs + files if os.path.islink(os.path.join(folder, n)) and not os.path.exists(os.path.join(folder, n))
        ]
    assert not broken, f"links that resolve to nothing: {broken}"


def test_project_conf_is_a_config_tree():
    conf = REPO / "conf"
    assert conf.is_dir() and not conf.is_symlink()
    yamls = list(conf.rglob("*.yaml"))
    assert yamls and all(p.parent.parent == conf for p in yamls), "conf/<group>/<option>.yaml files only"
