"""From Python: run the chess scenario, learn the hand path from its demonstrations (CSV files
in the run's demos/), and plot GMR's desired path with its band over the demonstrations.

    pip install ./python matplotlib
    python examples/learn_and_plot.py --out results/example

Writes <out>/chess/ (the run's results folder, as `imitate run` writes it) and
<out>/gmr_x.png. Run from the repository's root (the scenario's path is relative to it).
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import imitate


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("results/example"))
    parser.add_argument("--cells", type=int, default=5, help="cost map cells per axis")
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args()

    # 1. The whole pipeline, as `imitate run scenarios/chess.toml` runs it.
    results = imitate.run("scenarios/chess.toml", seed=args.seed, out=args.out / "chess",
                          cells=args.cells)
    passed = sum(results.checks.values())
    print(f"chess seed {args.seed}: {passed} of {len(results.checks)} checks passed")
    judged = results.summary["judged_method"]
    for c in results.summary["contexts"]:
        if c["method"] == judged:
            steps = len(results.reproductions.where(context=c["name"], method=judged))
            print(f"  {c['name']:<12} ({judged}, {steps} steps): ends {1000 * c['final_error']:.1f} mm "
                  f"from the task's end, mean cost H {c['mean_cost']:.2f}")

    # 2. Learn the hand path relative to the goal from the demonstrations' CSV files, with the
    #    scenario's settings for it (scenarios/chess.toml, [learning]).
    paths = sorted((args.out / "chess" / "demos").glob("x_*.csv"))
    demos, columns = imitate.read_demonstrations(paths)
    model = imitate.learn(demos, columns=columns, min_std=0.0058, covariance="total",
                          recognition="predictive", seed=args.seed)
    print(f"  hand path: {model.states} states by BIC over K = 1..15; "
          f"threshold {model.threshold:.2f} nats per sample")
    held_out, _ = imitate.read_demonstrations(sorted((args.out / "chess" / "demos" / "heldout").glob("x_*.csv")))
    other, _ = imitate.read_demonstrations(sorted((args.out / "chess" / "demos" / "other").glob("x_*.csv")))
    for name, d in [("held-out demonstration", held_out[0]), ("the sugar task's", other[0])]:
        r = imitate.recognize(model, d)
        print(f"  {name}: {r.per_sample:.2f} nats per sample, "
              f"{'accepted' if r.accepted else 'rejected'}")

    # 3. GMR on time: the desired path and Sigma(t), plotted with a 2-sigma band.
    t = np.linspace(*model.time_range, 200)
    mean, cov = model.regress(t)
    sd = np.sqrt(np.diagonal(cov, axis1=1, axis2=2))
    fig, axes = plt.subplots(1, len(columns), figsize=(4 * len(columns), 3.2), sharex=True)
    for j, (ax, name) in enumerate(zip(axes, columns)):
        for d in demos:
            ax.plot(d[:, 0], d[:, j + 1], color="0.6", lw=0.8)
        ax.fill_between(t, mean[:, j] - 2 * sd[:, j], mean[:, j] + 2 * sd[:, j],
                        color="tab:blue", alpha=0.25, lw=0, label="GMR mean ± 2 sd")
        ax.plot(t, mean[:, j], color="tab:blue", lw=2)
        ax.set_title(f"{name} (m, relative to the goal)")
        ax.set_xlabel("t (normalised)")
    axes[0].legend(loc="best", fontsize=8)
    fig.suptitle(f"Chess, seed {args.seed}: hand path of 5 demonstrations and GMR ({model.states} states)")
    fig.tight_layout()
    args.out.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out / "gmr_x.png", dpi=110)
    print(f"  figure: {args.out / 'gmr_x.png'}")


if __name__ == "__main__":
    main()
