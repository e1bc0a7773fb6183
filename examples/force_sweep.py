"""Sweep the grip force and plot the success rate (matplotlib, when it is installed).

    python examples/force_sweep.py [--scene scenes/default.toml] [--seeds 5] [--out force.png]

The grid is the sweep command line's (``sweep --param gripper.force_n=...``): each force runs
the scene's missions with seeds 0..N (the start perturbation below makes the seeds differ).
"""

import argparse

import ur5cell

FORCES_N = [0.3, 0.5, 0.7, 0.9, 1.2, 2.0, 5.0]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default="scenes/default.toml")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--out", default="force-sweep.png")
    args = parser.parse_args()

    rows = ur5cell.sweep(
        args.scene,
        params={"gripper.force_n": FORCES_N},
        seeds=args.seeds,
        overrides={"perturb.position_m": 0.01, "perturb.yaw_rad": 0.1},
        missions=["segregation"],
        as_frame=False,
    )
    rate = {}
    for force in FORCES_N:
        runs = [r for r in rows if r["gripper.force_n"] == force]
        rate[force] = sum(r["verdict"] == "pass" for r in runs) / len(runs)
        print(f"{force:5.2f} N: {rate[force]:4.0%} of {len(runs)} runs passed")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot")
        return
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(list(rate), list(rate.values()), marker="o")
    ax.set_xscale("log")
    ax.set_xticks(FORCES_N, [f"{f:g}" for f in FORCES_N])
    ax.minorticks_off()
    ax.set_xlabel("gripper.force_n (N)")
    ax.set_ylabel("success rate")
    ax.set_ylim(-0.05, 1.05)
    ax.set_title(f"{args.scene}: segregation, {args.seeds} seeds per force")
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
