"""run, random_scene and sweep against the command line: the same reports, rows and errors."""

import json
import threading

import pytest

import ur5cell
from conftest import cli

# The fields that differ between identical runs: the run's wall time and real-time factor
# (docs/report.md) and the planner's wall time in each task's plan and query.
WALL_CLOCK = ("wall_time_s", "real_time_factor")


def without_wall_clock(value):
    if isinstance(value, dict):
        return {k: without_wall_clock(v) for k, v in value.items() if k not in WALL_CLOCK}
    if isinstance(value, list):
        return [without_wall_clock(v) for v in value]
    return value


def test_run_gives_the_report_mission_writes_on_the_default_scene(mission_binary):
    code, out, err = cli(mission_binary, "--quiet", "--report", "-")
    assert code == 0, err
    expected = json.loads(out)
    report = ur5cell.run("scenes/default.toml")
    assert report["verdict"] == expected["verdict"] == "pass"
    assert report["state_hash"] == expected["state_hash"]
    assert without_wall_clock(report) == without_wall_clock(expected)


def test_overrides_seed_and_missions_are_the_cli_flags(mission_binary):
    args = ["--set", "gripper.force_n=0.3", "--mission", "segregation", "--seed", "3"]
    code, out, _ = cli(mission_binary, "--quiet", "--report", "-", *args)
    assert code == 1
    expected = json.loads(out)
    report = ur5cell.run(
        "scenes/default.toml", overrides={"gripper.force_n": 0.3}, seed=3, missions=["segregation"]
    )
    assert [m["name"] for m in report["missions"]] == ["segregation"]
    assert report["verdict"] == "fail"
    assert "slip" in [f["kind"] for f in report["missions"][0]["failures"]]
    assert without_wall_clock(report) == without_wall_clock(expected)


def test_a_random_scene_is_the_one_mission_random_runs(mission_binary, tmp_path):
    text = ur5cell.random_scene(5)
    saved = tmp_path / "seed5.toml"
    code, out, err = cli(
        mission_binary, "--quiet", "--random", "5", "--save-scene", str(saved), "--report", "-"
    )
    assert code in (0, 1), err
    expected = json.loads(out)
    report = ur5cell.run(text)
    assert report["state_hash"] == expected["state_hash"]
    assert report["verdict"] == expected["verdict"]
    # The same distribution given as a spec: a different seed is a different scene.
    assert ur5cell.random_scene(6) != text


def test_the_same_call_gives_the_same_report():
    a = ur5cell.run("scenes/default.toml", missions=["stacking"], seed=1)
    b = ur5cell.run("scenes/default.toml", missions=["stacking"], seed=1)
    assert without_wall_clock(a) == without_wall_clock(b)


def test_threads_run_simulations_at_once_and_each_gets_its_own_report():
    results = {}

    def work(force):
        results[force] = ur5cell.run(
            "scenes/default.toml", overrides={"gripper.force_n": force}, missions=["segregation"]
        )

    threads = [threading.Thread(target=work, args=(f,)) for f in (0.3, 20.0)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results[0.3]["verdict"] == "fail"
    assert results[20.0]["verdict"] == "pass"


def test_sweep_rows_are_runs_csv_rows_and_agree_with_run():
    rows = ur5cell.sweep(
        params={"gripper.force_n": [0.3, 20]}, missions=["segregation"], as_frame=False
    )
    assert [r["gripper.force_n"] for r in rows] == [0.3, 20]
    assert [r["verdict"] for r in rows] == ["fail", "pass"]
    assert list(rows[0])[:4] == ["point", "gripper.force_n", "seed", "verdict"]
    single = ur5cell.run("scenes/default.toml", overrides={"gripper.force_n": 20}, missions=["segregation"])
    assert rows[1]["state_hash"] == single["state_hash"]
    # The command line's grammar for the values gives the same grid.
    again = ur5cell.sweep(params=["gripper.force_n=0.3,20"], missions=["segregation"], as_frame=False)
    assert [r["state_hash"] for r in again] == [r["state_hash"] for r in rows]


def test_sweep_is_a_dataframe_when_pandas_is_there():
    pandas = pytest.importorskip("pandas")
    frame = ur5cell.sweep(params={"gripper.force_n": [20]}, missions=["segregation"])
    assert isinstance(frame, pandas.DataFrame)
    assert frame["verdict"].tolist() == ["pass"]


def cli_error(binary, *args):
    code, _, err = cli(binary, *args)
    assert code == 2, err
    return [line.removeprefix("mission: ") for line in err.strip().splitlines()]


@pytest.mark.parametrize(
    "call, exception, cli_args",
    [
        (lambda: ur5cell.run("scenes/missing.toml"), FileNotFoundError, ["--scene", "scenes/missing.toml"]),
        (
            lambda: ur5cell.run(overrides={"gripper.forse_n": 5}),
            ValueError,
            ["--set", "gripper.forse_n=5"],
        ),
        (
            lambda: ur5cell.run(overrides={"gripper.force_n": -1.0}),
            ValueError,
            ["--set", "gripper.force_n=-1.0"],
        ),
        (
            lambda: ur5cell.run(missions=["sorting"]),
            ValueError,
            ["--mission", "sorting"],
        ),
    ],
    ids=["missing file", "misspelt key", "bad value", "unknown mission"],
)
def test_bad_inputs_raise_with_the_cli_lines(mission_binary, call, exception, cli_args):
    with pytest.raises(exception) as caught:
        call()
    assert str(caught.value).splitlines() == cli_error(mission_binary, *cli_args)


def test_a_broken_scene_string_names_its_line_and_every_problem():
    with pytest.raises(ValueError, match=r"<scene>:1:"):
        ur5cell.run("[robot\nmodel = 'ur5'")
    with open("scenes/default.toml") as f:
        text = f.read()
    with pytest.raises(ValueError, match=r"physics\.dt_s"):
        ur5cell.run(text, overrides={"physics.dt_s": 1.0})


def test_bad_random_specs_and_sweep_grids_raise():
    with pytest.raises(ValueError, match="random"):
        ur5cell.random_scene(1, spec="cubes = [9, 1]")
    with pytest.raises(FileNotFoundError):
        ur5cell.random_scene(1, spec="no-such-spec.toml")
    with pytest.raises(ValueError, match="forse_n"):
        ur5cell.sweep(params={"gripper.forse_n": [1, 2]}, as_frame=False)
    with pytest.raises(TypeError):
        ur5cell.run(overrides={"gripper.force_n": object()})
