"""ur5cell: a UR5 arm with an RG2 gripper doing pick-and-place in a rapier3d cell.

The cell is the Rust workspace's: this package is a thin binding (pyo3). It reads the same
scene files, runs the same missions and returns the same reports as the ``mission`` and
``sweep`` command lines. See docs/python.md in the repository.

>>> import ur5cell
>>> report = ur5cell.run("scenes/default.toml", overrides={"gripper.force_n": 5.0})
>>> report["verdict"], report["state_hash"]

Errors carry the command line's messages: ``FileNotFoundError`` for a missing file,
``ValueError`` for a bad scene, key or value, ``RuntimeError`` when the simulation failed.
Every call that simulates releases the GIL, so threads can run several at once.
"""

from __future__ import annotations

import json
from typing import Any, Iterable, Mapping, Optional, Sequence, Union

from . import _native
from ._native import Episode

__all__ = ["run", "random_scene", "sweep", "Episode", "version", "toml_value"]

DEFAULT_SCENE = "scenes/default.toml"

Overrides = Union[Mapping[str, Any], Sequence[str], None]


def version() -> str:
    """The cell's version and git commit, as ``mission --version`` prints them."""
    return _native.version()


def toml_value(value: Any) -> str:
    """A Python value as the TOML literal a ``--set KEY=VALUE`` takes.

    Numbers and booleans become TOML numbers and booleans, lists and tuples TOML arrays; a
    string is taken as TOML text already (``'"tool0"'`` for a string value, ``"[1, 2]"``).
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, str):
        return value
    # numpy scalars and the like
    if hasattr(value, "item"):
        return toml_value(value.item())
    raise TypeError(f"cannot write {value!r} ({type(value).__name__}) as a TOML value")


def _overrides(overrides: Overrides) -> list:
    """``{"gripper.force_n": 5.0}`` or ``["gripper.force_n=5"]`` as ``--set`` strings."""
    if overrides is None:
        return []
    if isinstance(overrides, Mapping):
        return [f"{key}={toml_value(value)}" for key, value in overrides.items()]
    if isinstance(overrides, str):
        return [overrides]
    return [str(o) for o in overrides]


def run(
    scene: str = DEFAULT_SCENE,
    overrides: Overrides = None,
    seed: int = 0,
    missions: Optional[Iterable[str]] = None,
) -> dict:
    """Runs the scene's missions and returns the report ``mission --report`` writes, as a dict.

    ``scene`` is a scene file's path or a scene as a TOML string (``random_scene`` gives one);
    ``overrides`` are ``--set`` values (``{"gripper.force_n": 5.0}``); ``seed`` the start
    perturbation's and the perception noise's; ``missions`` the names to run (default: all).
    """
    names = None if missions is None else [str(m) for m in missions]
    text = _native.run_json(str(scene), _overrides(overrides), int(seed), names)
    return json.loads(text)


def random_scene(
    seed: int, spec: Optional[str] = None, base: str = DEFAULT_SCENE
) -> str:
    """A random feasible scene (``mission --random SEED``) in the cell of ``base``, as TOML.

    ``spec`` is a ``scene::random::RandomSpec`` as TOML text or a file's path (default: the
    default distribution). The result is a string ``run`` and ``gym.PickPlaceEnv`` take.
    """
    return _native.random_scene(int(seed), spec, str(base))


def _params(params: Any) -> list:
    """Sweep parameters: ``{"key": [v, ...]}`` or ``{"key": "VALUES"}`` (the CLI's grammar,
    ``"1:5:1"``, ``"0.5,1,2"``), or ``["key=VALUES", ...]``; the first varies slowest."""
    out = []
    items = params.items() if isinstance(params, Mapping) else None
    if items is None:
        for arg in params:
            key, sep, values = str(arg).partition("=")
            if not sep:
                raise ValueError(f"--param {arg}: expected KEY=VALUES")
            out.append((key, [values], True))
        return out
    for key, values in items:
        if isinstance(values, str):
            out.append((str(key), [values], True))
        else:
            out.append((str(key), [toml_value(v) for v in values], False))
    return out


def sweep(
    scene: str = DEFAULT_SCENE,
    params: Any = None,
    seeds: int = 1,
    overrides: Overrides = None,
    missions: Optional[Iterable[str]] = None,
    random: Optional[str] = None,
    jobs: Optional[int] = None,
    as_frame: Optional[bool] = None,
):
    """Runs a sweep as the ``sweep`` command line does, and returns its ``runs.csv`` rows.

    ``params`` is the grid (``{"gripper.force_n": [0.3, 0.6, 1.2]}``), ``seeds`` the runs per
    point (seed k is k), ``overrides`` the base ``--set`` values, ``missions`` a filter,
    ``random`` a random-scene spec (TOML text or a path; ``""``: the default distribution) to
    run random scenes instead of the scene's own, ``jobs`` the threads (default: every core).
    The rows are dicts with ``runs.csv``'s columns, in grid order; a pandas DataFrame when
    pandas is installed (or ``as_frame=True``), unless ``as_frame=False``.
    """
    text = _native.sweep_json(
        str(scene),
        _overrides(overrides),
        [] if missions is None else [str(m) for m in missions],
        _params(params or {}),
        int(seeds),
        random,
        None if jobs is None else int(jobs),
    )
    table = json.loads(text)
    columns = table["columns"]
    rows = [dict(zip(columns, row)) for row in table["rows"]]
    if as_frame is False:
        return rows
    try:
        import pandas
    except ImportError:
        if as_frame:
            raise
        return rows
    return pandas.DataFrame(rows, columns=columns)
