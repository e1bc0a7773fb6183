"""A Gymnasium environment on the cell: ``PickPlaceEnv``, registered as ``ur5cell/PickPlace-v0``.

Each step runs the physics for one control period through the runner's own servo, watch and
verdict (``runner::Episode`` in the Rust workspace); the reward is the verdict. See
docs/python.md for the spaces, the reward and its optional shaping, and the speed figures.

>>> import gymnasium, ur5cell.gym
>>> env = gymnasium.make("ur5cell/PickPlace-v0", scene="scenes/default.toml")
"""

from __future__ import annotations

import json
from typing import Any, Optional

import gymnasium
import numpy as np
from gymnasium import spaces

from . import DEFAULT_SCENE, _native, _overrides, random_scene

__all__ = ["PickPlaceEnv", "ENV_ID", "CONTROLS"]

ENV_ID = "ur5cell/PickPlace-v0"
CONTROLS = ("joint_position", "cartesian_delta")
REWARDS = ("sparse", "dense")
# Cubes the observation has room for with random scenes (the generator's widest preset has 8).
RANDOM_MAX_CUBES = 8


class PickPlaceEnv(gymnasium.Env):
    """One mission of a scene, controlled at ``control_hz``.

    Observation (a ``Dict``; float64): ``joint_pos`` and ``joint_vel`` (6, measured),
    ``gripper_width`` (1, m), ``tcp_pose`` (7: x, y, z, qx, qy, qz, qw in the world frame),
    ``cube_poses`` (cubes x 7, as perception sees them, in name order, zero rows past the
    scene's cubes), ``cube_mask`` (1 for a real cube), ``task_cube`` (one-hot: the cube of the
    current task) and ``task_target`` (3: where it is to go).

    Action (a ``Box``): ``control="joint_position"``: 6 joint targets (rad, within the model's
    limits) and the finger width (m, 0 closes with ``gripper.force_n``);
    ``"cartesian_delta"``: a TCP move ``[dx, dy, dz]`` (m, world frame, at most
    ``max_delta_m`` a step) and ``[rx, ry, rz]`` (a rotation vector, rad, at most
    ``max_delta_rad``), solved by the analytic IK nearest the commanded joints (no solution:
    the arm holds, ``info["ik_failed"]``), and the finger width.

    Reward: 1 when the episode ends judged a pass, else 0 (``reward="sparse"``); with
    ``reward="dense"`` plus ``dense_weight * (phi(s') - phi(s))``, the potential
    ``phi = tasks_done - |tcp - cube| - |cube - target|`` (metres, the current task, perceived
    poses). ``terminated``: judged (every task done and the hand withdrawn, or a failure the
    watch found: a collision, the protective stop, a drop...); ``truncated``: the scene's
    ``limits.mission_timeout_s`` (or ``max_episode_s``) passed.
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        scene: str = DEFAULT_SCENE,
        control: str = "joint_position",
        control_hz: float = 20.0,
        mission: int = 0,
        overrides: Any = None,
        random_scenes: bool = False,
        random_spec: Optional[str] = None,
        reward: str = "sparse",
        dense_weight: float = 1.0,
        max_delta_m: float = 0.05,
        max_delta_rad: float = 0.25,
        max_episode_s: Optional[float] = None,
        render_mode: Optional[str] = None,
    ):
        if control not in CONTROLS:
            raise ValueError(f"control={control!r}: expected one of {', '.join(CONTROLS)}")
        if reward not in REWARDS:
            raise ValueError(f"reward={reward!r}: expected one of {', '.join(REWARDS)}")
        if not (np.isfinite(control_hz) and control_hz > 0):
            raise ValueError(f"control_hz={control_hz!r}: expected a positive number")
        if render_mode is not None:
            raise ValueError(f"render_mode={render_mode!r}: the environment does not render")
        self.render_mode = None
        self.scene = str(scene)
        self.control = control
        self.period_s = 1.0 / float(control_hz)
        self.mission = int(mission)
        self.overrides = _overrides(overrides)
        self.random_scenes = bool(random_scenes)
        self.random_spec = random_spec
        self.reward_mode = reward
        self.dense_weight = float(dense_weight)
        self.max_episode_s = max_episode_s
        self._episode = None
        self._phi = 0.0
        # A first cell for the spaces (the scene's limits, fingers and cubes).
        probe = self._new_episode(0)
        lower, upper = (np.array(v, dtype=np.float64) for v in probe.joint_limits())
        self.open_width_m = probe.open_width_m()
        self.max_cubes = RANDOM_MAX_CUBES if self.random_scenes else len(probe.cube_names())
        inf = np.inf
        box = lambda *shape: spaces.Box(-inf, inf, shape=shape, dtype=np.float64)  # noqa: E731
        self.observation_space = spaces.Dict(
            {
                "joint_pos": box(6),
                "joint_vel": box(6),
                "gripper_width": box(1),
                "tcp_pose": box(7),
                "cube_poses": box(self.max_cubes, 7),
                "cube_mask": spaces.Box(0.0, 1.0, shape=(self.max_cubes,), dtype=np.float64),
                "task_cube": spaces.Box(0.0, 1.0, shape=(self.max_cubes,), dtype=np.float64),
                "task_target": box(3),
            }
        )
        if control == "joint_position":
            low = np.concatenate([lower, [0.0]])
            high = np.concatenate([upper, [self.open_width_m]])
        else:
            m, r = float(max_delta_m), float(max_delta_rad)
            low = np.array([-m] * 3 + [-r] * 3 + [0.0])
            high = np.array([m] * 3 + [r] * 3 + [self.open_width_m])
        self.action_space = spaces.Box(low, high, dtype=np.float64)

    def _new_episode(self, seed: int):
        scene = self.scene
        if self.random_scenes:
            scene = random_scene(seed, self.random_spec, base=self.scene)
        return _native.Episode(scene, self.overrides, int(seed), self.mission)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """Builds a fresh cell: the episode's seed (start perturbation, perception noise, and
        the random scene with ``random_scenes``) is ``seed`` when given, else drawn from the
        environment's generator. ``options={"mission": i}`` picks another mission."""
        super().reset(seed=seed)
        if options and "mission" in options:
            self.mission = int(options["mission"])
        episode_seed = seed if seed is not None else int(self.np_random.integers(0, 2**62))
        self._episode = self._new_episode(int(episode_seed))
        obs, seen = self._observe()
        self._phi = self._potential(seen)
        return obs, self._info(seen, "running")

    def step(self, action):
        if self._episode is None:
            raise RuntimeError("call reset() before step()")
        a = np.asarray(action, dtype=np.float64).reshape(7)
        if not np.all(np.isfinite(a)):
            raise ValueError(f"the action must be finite, got {a.tolist()}")
        ik_failed = False
        if self.control == "joint_position":
            q = a[:6]
        else:
            delta = np.clip(a[:6], self.action_space.low[:6], self.action_space.high[:6])
            q = self._episode.cartesian_target([float(x) for x in delta])
            if q is None:
                ik_failed = True
                q = self._episode.commanded_q()
        status = self._episode.step([float(x) for x in q], float(a[6]), self.period_s)
        obs, seen = self._observe()
        terminated = status == "finished"
        truncated = status == "time_limit" or (
            not terminated
            and self.max_episode_s is not None
            and seen[0] >= self.max_episode_s
        )
        info = self._info(seen, status)
        info["ik_failed"] = ik_failed
        reward = 1.0 if terminated and info.get("verdict") == "pass" else 0.0
        if self.reward_mode == "dense":
            phi = self._potential(seen)
            reward += self.dense_weight * (phi - self._phi)
            self._phi = phi
        return obs, float(reward), terminated, truncated, info

    def expert_action(self) -> Optional[np.ndarray]:
        """The runner's planner's action for the coming period, in this environment's action
        space; ``None`` when it has no advice (the episode ended or its plan failed)."""
        if self._episode is None:
            raise RuntimeError("call reset() before expert_action()")
        advice = self._episode.expert_action(self.period_s)
        if advice is None:
            return None
        q, width = advice
        if self.control == "joint_position":
            head = q
        else:
            head = self._episode.cartesian_delta_to(q)
        return np.array(list(head) + [width], dtype=np.float64)

    @property
    def episode(self):
        """The native ``ur5cell.Episode`` under way (for its state hash, steps, report)."""
        return self._episode

    def _observe(self):
        seen = self._episode.observe()
        time_s, q, qd, width, tcp, cubes, task, _done = seen
        poses = np.zeros((self.max_cubes, 7))
        mask = np.zeros(self.max_cubes)
        task_cube = np.zeros(self.max_cubes)
        target = np.zeros(3)
        names = [name for name, _ in cubes][: self.max_cubes]
        for i, (_name, pose) in enumerate(cubes[: self.max_cubes]):
            poses[i] = pose
            mask[i] = 1.0
        if task is not None:
            index, goal = task
            target[:] = goal
            cube = self._episode.task_cube(index)
            if cube in names:
                task_cube[names.index(cube)] = 1.0
        obs = {
            "joint_pos": np.array(q, dtype=np.float64),
            "joint_vel": np.array(qd, dtype=np.float64),
            "gripper_width": np.array([width], dtype=np.float64),
            "tcp_pose": np.array(tcp, dtype=np.float64),
            "cube_poses": poses,
            "cube_mask": mask,
            "task_cube": task_cube,
            "task_target": target,
        }
        return obs, seen

    def _potential(self, seen) -> float:
        _time, _q, _qd, _width, tcp, cubes, task, done = seen
        if task is None:
            return float(done)
        index, goal = task
        cube = dict(cubes).get(self._episode.task_cube(index))
        if cube is None:
            return float(done)
        tcp_p, cube_p = np.array(tcp[:3]), np.array(cube[:3])
        return float(done - np.linalg.norm(tcp_p - cube_p) - np.linalg.norm(cube_p - goal))

    def _info(self, seen, status: str) -> dict:
        time_s, *_rest, task, done = seen
        info = {
            "status": status,
            "time_s": time_s,
            "task": None if task is None else task[0],
            "tasks_done": done,
        }
        report = self._episode.report_json() if status == "finished" else None
        if report is not None:
            mission = json.loads(report)
            info["verdict"] = mission["verdict"]
            info["report"] = mission
        return info


def register() -> None:
    """Registers ``ur5cell/PickPlace-v0`` with Gymnasium (done on import)."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="ur5cell.gym:PickPlaceEnv")


register()
