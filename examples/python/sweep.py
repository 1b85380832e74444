#!/usr/bin/env python3
"""A loss sweep of the paper's closed loop, notebook style, with the bpe Python module.

For every probability of losing a neighbour estimate, a few seeds of the closed loop run in
process (bpe.simulate, the same numbers as ./bpe sim); the plot shows the position-error norm
against time per loss, and the final error against the loss.

    ./bpe build
    PYTHONPATH=build/release/python python3 examples/python/sweep.py --out out/sweep.png
    # installed: PYTHONPATH=PREFIX/lib/python3/dist-packages python3 sweep.py SCENARIO

Options: --losses 0,0.3,0.6,0.9  --seeds 3  --duration 10  (--quick: 2 losses, 1 seed, 2 s).
"""
import argparse
import os
import sys

import numpy as np

import bpe


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    default = os.path.join(here, "..", "..", "scenarios", "paper-closed-loop.yaml")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default=default)
    ap.add_argument("--losses", default="0,0.3,0.6,0.9")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--out", default="out/sweep.png")
    ap.add_argument("--quick", action="store_true", help="2 losses, 1 seed, 2 s (a smoke run)")
    args = ap.parse_args()
    losses = [float(x) for x in args.losses.split(",")]
    seeds, duration = args.seeds, args.duration
    if args.quick:
        losses, seeds, duration = [0.0, 0.5], 1, 2.0

    try:
        base = bpe.load_scenario(args.scenario)
    except bpe.ScenarioError as e:  # FILE:LINE: problem
        print(e, file=sys.stderr)
        return 2

    # One cell: every seed of every loss.
    curves, finals = {}, {}
    for loss in losses:
        s = bpe.load_scenario(args.scenario)
        s.network.neighbor.loss = loss
        runs = [bpe.simulate(s, seed=seed, duration=duration) for seed in range(1, seeds + 1)]
        curves[loss] = (runs[0]["t"], np.median([r["err_p"] for r in runs], axis=0))
        finals[loss] = [r["err_p"][-1] for r in runs]
        print(f"loss {loss:4.2f}: final err_p median {np.median(finals[loss]):.4g} "
              f"(worst {max(finals[loss]):.4g}) over {seeds} seed(s)")

    # The plot (matplotlib, no display needed).
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for loss, (t, e) in curves.items():
        a.semilogy(t, e, label=f"loss {loss:g}")
    a.set_xlabel("t (s)")
    a.set_ylabel("err_p (median over seeds)")
    a.set_title(f"{base.name}: neighbour loss")
    a.legend()
    b.plot(losses, [np.median(finals[x]) for x in losses], "o-")
    b.set_xlabel("neighbour loss probability")
    b.set_ylabel(f"final err_p at t = {duration:g} s")
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    fig.savefig(args.out, dpi=100)
    print(f"plot in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
