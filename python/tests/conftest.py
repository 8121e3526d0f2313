"""Shared fixtures: the CLI binary the results are compared with, the shared data folder, and
the hand search path (the shared data's hands, as the test command sets it)."""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _data() -> pathlib.Path:
    for d in [os.environ.get("SEMGRASP_DATA"), ROOT.parent / "shared" / "data"]:
        if d and (pathlib.Path(d) / "MANIFEST.md").is_file():
            return pathlib.Path(d).resolve()
    raise RuntimeError("the shared test data was not found: set SEMGRASP_DATA to the folder that holds MANIFEST.md")


DATA = _data()
os.environ.setdefault("SEMGRASP_HANDS", str(DATA / "hands"))


def _binary() -> pathlib.Path:
    b = os.environ.get("SEMGRASP_BIN")
    path = pathlib.Path(b) if b else ROOT / "target" / "debug" / "semgrasp"
    if not path.is_file():
        raise RuntimeError(f"the semgrasp binary {path} is not built (cargo build, or set SEMGRASP_BIN)")
    return path


BIN = _binary()


def cli(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Runs the CLI; with `check`, asserts it succeeded."""
    r = subprocess.run([str(BIN), *map(str, args)], capture_output=True, text=True, timeout=600)
    if check:
        assert r.returncode == 0, f"semgrasp {' '.join(map(str, args))} failed: {r.stderr}"
    return r


def cli_json(*args: str):
    return json.loads(cli(*args).stdout)


def cli_error(*args: str) -> str:
    """The message the CLI prints for a bad input (`error: MSG`, exit code 1)."""
    r = cli(*args, check=False)
    assert r.returncode == 1, (r.returncode, r.stderr)
    line = r.stderr.strip().splitlines()[-1]
    assert line.startswith("error: "), r.stderr
    return line[len("error: "):]


def same(a, b) -> bool:
    """Bit-identical numbers (NaN equal to NaN)."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    return a.shape == b.shape and bool(np.all((a == b) | (np.isnan(a) & np.isnan(b))))


@pytest.fixture(scope="session")
def mustard() -> pathlib.Path:
    return DATA / "objects" / "ycb_006_mustard_bottle" / "textured.obj"
