"""Figures of a demonstration: marker heights with the contact-stage split, and a snapshot strip
of the demonstrator at each stage (the paper's Fig. 1)."""
from __future__ import annotations

import numpy as np

from toolbox.plots import STYLE, save

__all__ = ["plot_marker_heights", "plot_stage_snapshots", "SKELETON"]

SKELETON = [("head", "l_shoulder"), ("head", "r_shoulder"), ("l_shoulder", "r_shoulder"),
            ("l_shoulder", "l_elbow"), ("l_elbow", "l_wrist"), ("r_shoulder", "r_elbow"), ("r_elbow", "r_wrist"),
            ("l_shoulder", "l_hip"), ("r_shoulder", "r_hip"), ("l_hip", "r_hip"),
            ("l_hip", "l_knee"), ("l_knee", "l_ankle"), ("r_hip", "r_knee"), ("r_knee", "r_ankle")]


def plot_marker_heights(demo, stages, path_stem, markers=None, formats=("png", "pdf")):
    """Marker heights [m] over time [s], stage bands and the contact tags."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    markers = markers or [m for m in demo.markers.names if m != demo.obstacle.marker]
    t = demo.markers.times
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots(figsize=(9, 3.6))
        t = demo.markers.times
        floor = float(np.nanmedian(demo.obstacle_origin()[:, 2])) + demo.obstacle.floor_z
        for name in markers:
            ax.plot(t, demo.markers.marker(name)[:, 2] - floor, lw=1, label=name)
        for st in stages:
            ax.axvspan(st.t_start, st.t_end, color=f"C{st.index % 2 + 7}", alpha=0.08)
            ax.text(0.5 * (st.t_start + st.t_end), 0.02, f"S{st.index}", transform=ax.get_xaxis_transform(),
                    ha="center", fontsize=8, weight="bold")
        for e in demo.events:
            ax.axvline(e.time, color="k" if e.kind == "make" else "0.6", lw=0.6, ls="-" if e.kind == "make" else ":")
        for b in demo.obstacle.boxes:
            ax.axhline(b.top_z - demo.obstacle.floor_z, color="saddlebrown", lw=1, ls="--")
            ax.text(t[-1], b.top_z - demo.obstacle.floor_z, f" {b.name}", color="saddlebrown", fontsize=7, va="bottom")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("marker height above the floor [m]")
        ax.set_title("Demonstration: marker heights, contact tags (solid: make, dotted: break) and stages")
        ax.legend(ncol=1 if len(markers) <= 20 else 2, fontsize=7 if len(markers) <= 40 else 5, loc="center left",
                  bbox_to_anchor=(1.01, 0.5))
        paths = save(fig, path_stem, formats)
        plt.close(fig)
    return paths


def plot_stage_snapshots(demo, stages, path_stem, formats=("png", "pdf")):
    """Side view (x-z) of the demonstrator at the middle of each stage's hold, with the table
    and the stage's contacts marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    origin = np.nanmedian(demo.obstacle_origin(), axis=0)
    floor = origin[2] + demo.obstacle.floor_z
    ob = demo.obstacle
    with plt.rc_context(STYLE):
        top = max(1.9, float(np.nanmax([np.nanmax(p[:, 2]) for p in demo.markers.positions.values()])) - floor + 0.1)
        fig, axes = plt.subplots(1, len(stages), figsize=(2.0 * len(stages), 3.0 * top / 1.9), sharey=True)
        axes = np.atleast_1d(axes)
        for ax, st in zip(axes, stages):
            t_mid = st.t_start + 0.4 * (st.t_end - st.t_start)
            i = int(np.argmin(np.abs(demo.markers.times - t_mid)))
            pts = {n: demo.markers.marker(n)[i] for n in demo.markers.names}
            for b in ob.boxes:
                ax.add_patch(Rectangle((origin[0] + b.offset[0] - b.size[0] / 2, origin[2] + b.offset[2] - b.size[2] / 2),
                                       b.size[0], b.size[2], color="burlywood", alpha=0.7))
            ax.axhline(floor, color="k", lw=1)
            for a, b in SKELETON:
                if a in pts and b in pts:
                    ax.plot([pts[a][0], pts[b][0]], [pts[a][2], pts[b][2]], "-", color="C0" if "l_" in a + b else "C1", lw=2)
            for n in st.contacts:
                ax.plot(pts[n][0], pts[n][2], "o", color="red", ms=5)
            ax.set_title(f"S{st.index}: t = {t_mid:.1f} s", fontsize=8)
            ax.set_aspect("equal")
            if ob.boxes:
                front = origin[0] + ob.boxes[0].front_top[0]
                ax.set_xlim(front - 0.8, front + 0.9)
            else:  # no obstacle: centre on the demonstrator
                xs = [p[0] for p in pts.values() if np.isfinite(p[0])]
                cx = float(np.median(xs)) if xs else 0.0
                ax.set_xlim(cx - 0.85, cx + 0.85)
            ax.set_ylim(floor - 0.05, floor + top)
            ax.set_xlabel("x [m]")
        axes[0].set_ylabel("z [m]")
        fig.suptitle("Demonstration stages (red: contacts of the stage)")
        paths = save(fig, path_stem, formats)
        plt.close(fig)
    return paths
