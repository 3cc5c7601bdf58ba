"""A static figure of one run: trajectories, the SEC, multiplicities labelled."""
from __future__ import annotations

from collections import Counter


def plot_run(result, path, kernel) -> None:
    """Write a PNG of ``result`` (a run recorded with ``record=True``) to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..geometry.sec import smallest_enclosing_circle

    traj = result.trajectory
    n = traj[0].n
    fig, ax = plt.subplots(figsize=(6.4, 6.4))
    for r in range(n):
        xs = [float(c.positions[r][0]) for c in traj]
        ys = [float(c.positions[r][1]) for c in traj]
        ax.plot(xs, ys, "-", lw=0.8, alpha=0.7)
    for conf, style, label in ((traj[0], dict(marker="o", mfc="none", mec="k"), "start"),
                               (traj[-1], dict(marker="*", color="tab:red", ms=12), "end")):
        counts = Counter(conf.positions)
        ax.plot([float(p[0]) for p in counts], [float(p[1]) for p in counts], ls="none",
                label=label, **style)
        for p, k in counts.items():
            if k > 1:
                ax.annotate(f"{k}", (float(p[0]), float(p[1])), textcoords="offset points",
                            xytext=(5, 5), fontsize=8)
    last = [] if traj[-1].is_gathered else [(traj[-1], "-", "final SEC")]
    for conf, ls, label in [(traj[0], "--", "SEC at start"), *last]:
        sec = smallest_enclosing_circle(conf.points, kernel.scaled(conf.points))
        r = float(sec.r2) ** 0.5
        cx, cy = float(sec.centre[0]), float(sec.centre[1])
        ax.add_patch(plt.Circle((cx, cy), r, fill=False, ls=ls, color="gray", label=label))
        ax.plot([cx], [cy], "+", color="gray")
    ax.set_aspect("equal")
    ax.legend(loc="upper right", fontsize=8)
    p = result.parameters
    ax.set_title(f"{p['algorithm']}, n={result.n}, {p['scheduler']}, {p['movement']}: "
                 f"{result.outcome} ({result.instants} instants)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
