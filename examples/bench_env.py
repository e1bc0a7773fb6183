"""Speed of the Gymnasium environment against the runner: the figures in docs/python.md.

For each mission of the scene, the expert drives ``PickPlaceEnv`` at ``--hz`` from Python and
the same episode from Rust (``Episode.run_expert_in_rust``); the time inside ``step`` is
compared, and the physics steps per second against ``mission --bench`` on the same scene.

    python examples/bench_env.py [--scene scenes/default.toml] [--hz 20] [--runs 3]
"""

import argparse
import re
import statistics
import subprocess
import time

import ur5cell
import ur5cell.gym


class TimedEpisode:
    """The native episode, with the time spent in its ``step`` (the Rust side) summed."""

    def __init__(self, native):
        self.native, self.seconds = native, 0.0

    def step(self, *args):
        t = time.perf_counter()
        status = self.native.step(*args)
        self.seconds += time.perf_counter() - t
        return status

    def __getattr__(self, name):
        return getattr(self.native, name)


def python_episode(scene, mission, hz):
    env = ur5cell.gym.PickPlaceEnv(scene=scene, mission=mission, control_hz=hz)
    env.reset(seed=0)
    timed = env._episode = TimedEpisode(env._episode)
    n, stepping = 0, 0.0
    while True:
        action = env.expert_action()
        if action is None:
            break
        t = time.perf_counter()
        _, _, terminated, truncated, info = env.step(action)
        stepping += time.perf_counter() - t
        n += 1
        if terminated or truncated:
            break
    return n, stepping, env.episode.steps(), info.get("verdict"), timed.seconds


def rust_episode(scene, mission, hz):
    episode = ur5cell.Episode(scene, [], 0, mission)
    n, stepping, _total = episode.run_expert_in_rust(1.0 / hz)
    return n, stepping, episode.steps()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default="scenes/default.toml")
    parser.add_argument("--hz", type=float, default=20.0)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--mission-binary", default="target/release/mission")
    args = parser.parse_args()

    out = subprocess.run(
        [args.mission_binary, "--scene", args.scene, "--bench", str(args.runs), "--quiet"],
        capture_output=True, text=True, check=False,
    ).stdout
    bench = re.search(r"([0-9.]+) steps/s", out)
    runner_rate = float(bench.group(1)) if bench else float("nan")
    print(f"mission --bench {args.runs}: {runner_rate:.0f} physics steps/s")

    missions = len(ur5cell.run(args.scene)["missions"])
    py, rs = [], []
    for _ in range(args.runs):
        totals_py = [0, 0.0, 0, 0.0]
        totals_rs = [0, 0.0, 0]
        for m in range(missions):
            n, s, steps, verdict, native = python_episode(args.scene, m, args.hz)
            assert verdict == "pass", (m, verdict)
            totals_py = [totals_py[0] + n, totals_py[1] + s, totals_py[2] + steps, totals_py[3] + native]
            n, s, steps = rust_episode(args.scene, m, args.hz)
            totals_rs = [totals_rs[0] + n, totals_rs[1] + s, totals_rs[2] + steps]
        py.append(totals_py)
        rs.append(totals_rs)
    n, steps = py[0][0], py[0][2]
    t_py = statistics.median(r[1] for r in py)
    t_rs = statistics.median(r[1] for r in rs)
    print(f"{n} control steps at {args.hz:g} Hz, {steps} physics steps, both missions, under the expert")
    print(f"  Python env.step: {t_py:.3f} s = {n / t_py:.0f} env steps/s, {steps / t_py:.0f} physics steps/s")
    print(f"  Rust Episode::step: {t_rs:.3f} s = {n / t_rs:.0f} env steps/s, {steps / t_rs:.0f} physics steps/s")
    layer = statistics.median((r[1] - r[3]) / r[0] for r in py)
    share = statistics.median((r[1] - r[3]) / r[1] for r in py)
    print(f"  Python layer (env.step less the native call, same runs): {layer * 1e6:.1f} us per step ({share * 100:.1f} % of env.step)")
    print(f"  env.step against Rust's Episode::step: {(t_py - t_rs) / n * 1e6:.1f} us per step ({(t_py / t_rs - 1) * 100:.1f} %; other runs, noisier)")
    e = ur5cell.Episode(args.scene, [], 0, 0)
    t = time.perf_counter()
    for _ in range(10000):
        e.steps()
    print(f"  a native call's own cost (Episode.steps): {(time.perf_counter() - t) / 10000 * 1e6:.2f} us")
    print(f"  env vs mission --bench: {(steps / t_py) / runner_rate * 100:.1f} % of the runner's physics steps/s")


if __name__ == "__main__":
    main()
