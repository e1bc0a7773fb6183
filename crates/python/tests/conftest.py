"""Shared fixtures: the tests run from the repository root (the scenes' relative paths), and
the `mission` binary is the release build's (`UR5CELL_MISSION` names another)."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(autouse=True)
def at_repo_root(monkeypatch):
    monkeypatch.chdir(REPO)


@pytest.fixture(scope="session")
def mission_binary():
    path = pathlib.Path(os.environ.get("UR5CELL_MISSION", REPO / "target/release/mission"))
    if not path.is_file():
        subprocess.run(
            ["cargo", "build", "--release", "--locked", "--bin", "mission"], cwd=REPO, check=True
        )
    return str(path)


def cli(binary, *args):
    """Runs the `mission` binary from the repository root: (exit code, stdout, stderr)."""
    done = subprocess.run([binary, *args], cwd=REPO, capture_output=True, text=True)
    return done.returncode, done.stdout, done.stderr
