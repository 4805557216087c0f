"""The flocculation index of a flocs run against time, or of a study against N and mu.

    python plotFlocs.py CASE            # CASE/flocs.png and a table on stdout
    python plotFlocs.py --study RUNS    # RUNS/flocs-study.png from RUNS/N<N>-mu<mu>

From the cloud's log line per flow step (docs/model.md section 12)::

    fiberCloud: contacts C (sliding S), min gap G m; alongX: M per fibre, variance/mean I; ...

the contacts per fibre with other fibres' segments, per set: their mean M and the index
I = variance/mean (1 for fibres placed independently: Poisson; above 1 where contacts
gather into flocs). With several sets of equal counts the suspension's mean is the mean of
the sets' means, its variance the pooled one (the sets' variances plus the variance of
their means).
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import numpy as np

LINE = re.compile(r"^fiberCloud: contacts (\d+) \(sliding (\d+)\), min gap (\S+)(.*)$")
SET = re.compile(r"; (\w+): ([0-9.eE+-]+) per fibre, variance/mean ([0-9.eE+-]+)")
TIME = re.compile(r"^Time = ([0-9.eE+-]+)$")


def series(case: Path) -> dict[str, np.ndarray]:
    """Per flow step: time [s], contacts, sliding, mean contacts per fibre, index."""
    rows = []
    t = 0.0
    for line in (case / "log.fiberIcoFoam").read_text().splitlines():
        if m := TIME.match(line):
            t = float(m[1])
        elif m := LINE.match(line):
            sets = SET.findall(m[4])
            if not sets:
                continue
            means = np.array([float(s[1]) for s in sets])
            var = np.array([float(s[1]) * float(s[2]) for s in sets])
            mean = float(means.mean())
            pooled = float(var.mean() + means.var())
            rows.append((t, int(m[1]), int(m[2]), mean, pooled / mean if mean > 0 else 0.0))
    if not rows:
        sys.exit(f"{case}: no contact lines in log.fiberIcoFoam")
    a = np.array(rows)
    return {k: a[:, i] for i, k in enumerate(("t", "contacts", "sliding", "mean", "index"))}


def plot_case(case: Path) -> None:
    """Write CASE/flocs.png (contacts per fibre and the index against time), print a table."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = series(case)
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(s["t"], s["mean"])
    ax[0].set(xlabel="t [s]", ylabel="contacts per fibre", title=case.resolve().name)
    ax[1].plot(s["t"], s["index"])
    ax[1].axhline(1, color="grey", lw=0.8, ls="--")
    ax[1].set(xlabel="t [s]", ylabel="variance/mean of contacts per fibre")
    fig.tight_layout()
    fig.savefig(case / "flocs.png", dpi=110)
    print("t [s]  contacts  sliding  per fibre  index")
    for i in np.linspace(0, len(s["t"]) - 1, min(len(s["t"]), 6)).astype(int):
        print(f"{s['t'][i]:.4g}  {int(s['contacts'][i])}  {int(s['sliding'][i])}  "
              f"{s['mean'][i]:.3g}  {s['index'][i]:.3g}")


def plot_study(runs: Path) -> None:
    """Write RUNS/flocs-study.png: the index against time, N and mu; print a table."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = {}
    for d in sorted(runs.glob("N*-mu*")):
        m = re.fullmatch(r"N([0-9.]+)-mu([0-9.]+)", d.name)
        if m and (d / "log.fiberIcoFoam").is_file():
            cases[(float(m[1]), float(m[2]))] = series(d)
    if not cases:
        sys.exit(f"{runs}: no N<N>-mu<mu> runs")
    Ns = sorted({k[0] for k in cases})
    mus = sorted({k[1] for k in cases})
    fig, ax = plt.subplots(1, 3, figsize=(15, 4))
    print("N  mu  per fibre (end)  index (start)  index (end, mean of the last fifth)")
    for (N, mu), s in sorted(cases.items()):
        ax[0].plot(s["t"], s["index"], label=f"N {N:g}, mu {mu:g}")
        tail = s["index"][-max(1, len(s["index"]) // 5):]
        print(f"{N:g}  {mu:g}  {s['mean'][-1]:.3g}  {s['index'][0]:.3g}  {tail.mean():.3g}")
    ax[0].set(xlabel="t [s]", ylabel="variance/mean")
    ax[0].legend(fontsize=6)

    def end(s: dict[str, np.ndarray]) -> float:
        return float(s["index"][-max(1, len(s["index"]) // 5):].mean())

    for mu in mus:
        ax[1].plot(Ns, [end(cases[(N, mu)]) for N in Ns if (N, mu) in cases], "o-",
                   label=f"mu {mu:g}")
    ax[1].set(xscale="log", xlabel="crowding factor N", ylabel="index at the end")
    ax[1].legend()
    for N in Ns:
        ax[2].plot(mus, [end(cases[(N, mu)]) for mu in mus if (N, mu) in cases], "o-",
                   label=f"N {N:g}")
    ax[2].set(xlabel="friction mu", ylabel="index at the end")
    ax[2].legend()
    fig.tight_layout()
    fig.savefig(runs / "flocs-study.png", dpi=110)


def main() -> None:
    """Command line: a case, or --study and the runs folder."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("path", type=Path)
    ap.add_argument("--study", action="store_true")
    a = ap.parse_args()
    (plot_study if a.study else plot_case)(a.path)


if __name__ == "__main__":
    main()
