"""The Gymnasium environment: its contract (check_env), its expert, its verdicts, determinism."""

import warnings

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import ur5cell  # noqa: E402
import ur5cell.gym  # noqa: E402
from ur5cell.gym import PickPlaceEnv  # noqa: E402


def run_expert(env, seed=0):
    """Steps `env` under its expert to the end: the last step's result and the step count."""
    env.reset(seed=seed)
    n, total = 0, 0.0
    while True:
        action = env.expert_action()
        assert action is not None, "the expert has advice until the episode ends"
        assert env.action_space.contains(action)
        obs, reward, terminated, truncated, info = env.step(action)
        n, total = n + 1, total + reward
        if terminated or truncated:
            return obs, total, terminated, truncated, info, n


@pytest.mark.parametrize("control", ["joint_position", "cartesian_delta"])
def test_check_env_passes(control):
    with warnings.catch_warnings():
        # Its advice on normalised and bounded spaces: the spaces are in SI units on purpose.
        warnings.simplefilter("ignore", UserWarning)
        check_env(PickPlaceEnv(control=control), skip_render_check=True)


def test_the_registered_id_makes_the_environment():
    env = gymnasium.make("ur5cell/PickPlace-v0", control_hz=10)
    assert isinstance(env.unwrapped, PickPlaceEnv)
    assert env.unwrapped.period_s == pytest.approx(0.1)


@pytest.mark.parametrize("control", ["joint_position", "cartesian_delta"])
def test_the_expert_does_a_mission_to_a_judged_pass(control):
    env = PickPlaceEnv(control=control, mission=0)
    obs, total, terminated, truncated, info, n = run_expert(env)
    assert terminated and not truncated
    assert info["verdict"] == "pass", info["report"]["failures"]
    assert total == 1.0
    assert info["tasks_done"] == 3
    assert all(t["status"] == "done" for t in info["report"]["tasks"])
    # Every cube judged on its target, within the verdict's tolerances.
    assert all(c["ok"] for c in info["report"]["cubes"])
    assert obs["cube_mask"].sum() == 3
    # At 20 Hz: about the runner's 44.7 s of segregation, in control periods.
    assert 600 < n < 1200


def test_the_same_seed_gives_the_same_episode():
    a, b = PickPlaceEnv(), PickPlaceEnv()
    rng = np.random.default_rng(7)
    obs_a, _ = a.reset(seed=3)
    obs_b, _ = b.reset(seed=3)
    for _ in range(40):
        expert = a.expert_action()
        assert np.array_equal(expert, b.expert_action())
        # The expert's action, disturbed a little: a run the runner never makes.
        action = np.clip(expert + rng.normal(0, 0.01, 7), a.action_space.low, a.action_space.high)
        obs_a, *_ = a.step(action)
        obs_b, *_ = b.step(action)
        for key in obs_a:
            assert np.array_equal(obs_a[key], obs_b[key]), key
    assert a.episode.state_hash() == b.episode.state_hash()
    c = PickPlaceEnv()
    c.reset(seed=3)
    c.step(a.action_space.low)
    assert c.episode.state_hash() != a.episode.state_hash()


def test_an_arm_driven_into_its_table_is_a_collision_that_ends_the_episode_unrewarded():
    env = PickPlaceEnv()
    obs, _ = env.reset(seed=0)
    q = obs["joint_pos"].copy()
    for _ in range(200):
        q[1] += 0.05
        q[2] -= 0.02
        obs, reward, terminated, truncated, info = env.step(np.concatenate([q, [0.08]]))
        if terminated or truncated:
            break
    assert terminated and not truncated
    assert info["verdict"] == "fail"
    assert reward == 0.0
    kinds = [f["kind"] for f in info["report"]["failures"]]
    assert kinds and kinds[0] in ("collision", "protective_stop", "blocked"), kinds


def test_the_time_limit_truncates():
    env = PickPlaceEnv(max_episode_s=1.0)
    obs, _ = env.reset(seed=0)
    hold = np.concatenate([obs["joint_pos"], [env.open_width_m]])
    for _ in range(100):
        _, reward, terminated, truncated, info = env.step(hold)
        if terminated or truncated:
            break
    assert truncated and not terminated
    assert info["time_s"] == pytest.approx(1.0, abs=0.06)
    assert "verdict" not in info


def test_dense_shaping_rewards_progress_and_keeps_the_verdict():
    env = PickPlaceEnv(reward="dense")
    env.reset(seed=0)
    rewards = []
    for _ in range(120):
        _, reward, terminated, truncated, _ = env.step(env.expert_action())
        rewards.append(reward)
        assert not (terminated or truncated)
    # The expert approaches the first cube: the potential rises.
    assert sum(rewards) > 0.05
    with pytest.raises(ValueError, match="reward"):
        PickPlaceEnv(reward="shaped")


def test_bad_arguments_raise():
    with pytest.raises(ValueError, match="control"):
        PickPlaceEnv(control="torque")
    with pytest.raises(ValueError, match="control_hz"):
        PickPlaceEnv(control_hz=0)
    with pytest.raises(FileNotFoundError):
        PickPlaceEnv(scene="scenes/none.toml")
    with pytest.raises(ValueError, match="segregation"):
        PickPlaceEnv(mission=9)
    env = PickPlaceEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.full(7, np.nan))


def test_random_scenes_reset_into_new_cells():
    env = PickPlaceEnv(random_scenes=True)
    obs, _ = env.reset(seed=11)
    assert obs["cube_poses"].shape == (ur5cell.gym.RANDOM_MAX_CUBES, 7)
    n = int(obs["cube_mask"].sum())
    assert 1 <= n <= ur5cell.gym.RANDOM_MAX_CUBES
    again, _ = env.reset(seed=11)
    assert np.array_equal(obs["cube_poses"], again["cube_poses"])
