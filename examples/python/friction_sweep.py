"""The quick 2D pile at three friction coefficients, from Python.

Each run is the preset `assets/scenarios/quick-2d-dry.toml` (2 000 discs settled in a box
40 mm wide, the box lifted at 1 cm/s, 2 s simulated) with its `default_friction` set to one
of the values: the final flank angles (left and right of the axis) are printed as a table,
and where matplotlib is installed, `runs/examples/friction_sweep/friction_sweep.png` plots
them against the friction with the frame of each final pile.

    pip install ./crates/python matplotlib
    python examples/python/friction_sweep.py                  # about 3 minutes a run here
    python examples/python/friction_sweep.py --duration 0.5   # a quick look: piles still flowing

Ctrl-C stops the run in progress at the end of its step (KeyboardInterrupt).
"""

import argparse
import pathlib

import talus

ROOT = pathlib.Path(__file__).resolve().parents[2]
PRESET = ROOT / "assets" / "scenarios" / "quick-2d-dry.toml"
OUT = pathlib.Path("runs") / "examples" / "friction_sweep"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mu", type=float, nargs="+", default=[0.2, 0.4, 0.6])
    parser.add_argument("--duration", type=float, help="simulated time (s), default the preset's")
    parser.add_argument("--threads", type=int, help="threads (default: one per core)")
    args = parser.parse_args()

    rows, frames = [], []
    for mu in args.mu:
        scenario = talus.Scenario.load(PRESET)
        scenario.set("mu", mu)
        if args.duration is not None:
            scenario.set("duration", args.duration)
        sim = talus.Simulation(scenario, threads=args.threads)
        print(f"mu = {mu}: {sim.grain_count} grains")
        sim.run()
        final = sim.summary()["final"]
        rows.append((mu, final["angle_left_flank_deg"], final["angle_right_flank_deg"], final["height_m"]))
        frames.append(sim.frame(width=960, height=540))

    print(f"\n{'mu':>5} {'left (deg)':>11} {'right (deg)':>12} {'height (mm)':>12}")
    for mu, left, right, height in rows:
        print(f"{mu:>5.2f} {left:>11.1f} {right:>12.1f} {1e3 * height:>12.2f}")

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("\n(matplotlib is not installed: no plot)")
        return
    fig = plt.figure(figsize=(12, 3 + 2.2 * len(rows)), constrained_layout=True)
    grid = fig.add_gridspec(len(rows), 2, width_ratios=[1, 1.6])
    angles = fig.add_subplot(grid[:, 0])
    mus = [r[0] for r in rows]
    angles.plot(mus, [r[1] for r in rows], "o-", label="left flank")
    angles.plot(mus, [r[2] for r in rows], "s-", label="right flank")
    angles.set_xlabel("friction coefficient mu")
    angles.set_ylabel("final flank angle (deg)")
    angles.grid(alpha=0.3)
    angles.legend()
    for k, (image, mu) in enumerate(zip(frames, mus)):
        ax = fig.add_subplot(grid[k, 1])
        ax.imshow(image)
        ax.set_title(f"mu = {mu}", fontsize=10)
        ax.axis("off")
    OUT.mkdir(parents=True, exist_ok=True)
    path = OUT / "friction_sweep.png"
    fig.savefig(path, dpi=100)
    print(f"\n{path}")


if __name__ == "__main__":
    main()
