"""A static figure of one run: trajectories, the SEC, multiplicities labelled."""
from __future__ import annotations

from collections import Counter

from ..claims.certify import Invalid, replay
from ..geometry.kernel import make_kernel
from ..geometry.sec import smallest_enclosing_circle
from ..claims.replay import unrolled


def plot_run(result, path) -> None:
    """Write a PNG of ``result`` (a run recorded with ``record=True``) to ``path``."""
    p = result.parameters
    kernel = make_kernel(p["arithmetic"], tolerance=p.get("tolerance", 1e-9))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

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


def plot_certificate(cert: dict, path, passes: int = 6) -> None:
    """A PNG of a certificate's execution, as ``gatherlab certify`` replays it:
    every robot's path, multiplicities at the start and at the end, and for a
    non-gathering loop the configuration where the loop begins, with the loop
    repeated ``passes`` times (when its relabelled repetition replays as is)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    configs = replay(cert)[0]
    if cert.get("kind") == "non-gathering" and passes > 1:
        try:
            configs = replay(unrolled(cert, passes - 1))[0]
        except Invalid:
            pass
    n = len(configs[0])
    fig, ax = plt.subplots(figsize=(6.4, 6.4))
    for r in range(n):
        xs = [float(c[r][0]) for c in configs]
        ys = [float(c[r][1]) for c in configs]
        ax.plot(xs, ys, "-", lw=0.9, alpha=0.8)
    marks = [(configs[0], dict(marker="o", mfc="none", mec="k", ms=9), "start"),
             (configs[-1], dict(marker="*", color="tab:red", ms=12), "end")]
    if cert.get("kind") == "non-gathering":
        marks.insert(1, (configs[cert["loop_start"]], dict(marker="s", mfc="none", mec="tab:blue", ms=11),
                         f"loop start (instant {cert['loop_start']})"))
    for conf, style, label in marks:
        counts = Counter(conf)
        ax.plot([float(p[0]) for p in counts], [float(p[1]) for p in counts], ls="none", label=label, **style)
        for p, k in counts.items():
            if k > 1:
                ax.annotate(str(k), (float(p[0]), float(p[1])), textcoords="offset points", xytext=(6, 4), fontsize=8)
    ax.set_aspect("equal")
    ax.legend(loc="best", fontsize=8)
    what = (f"claim {cert['claim']} fails at instant {cert['instant']}" if cert.get("kind") == "safety"
            else f"never gathers: loop from instant {cert['loop_start']}, scale² {cert.get('scale_squared')}"
            + (f", {passes} passes" if passes > 1 else ""))
    ax.set_title(f"{cert['algorithm']}, n = {n}: {what}", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
