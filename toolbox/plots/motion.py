"""Figures of a motion and its execution (from plan.json's motion block and check.json's
execution block, so they can be redrawn without re-simulating)."""
from __future__ import annotations

import numpy as np

from toolbox.plots import STYLE, save

__all__ = ["plot_contact_schedule", "plot_robustness"]


def plot_contact_schedule(plan: dict, execution: dict | None, path_stem, formats=("png", "pdf")) -> list:
    """Three panels over time [s]: which contact sites are planned in contact (bars) and touching
    in PyBullet (dots); planned (dashed) vs executed (solid) normal force per site [N]; planned vs
    executed base height [m]. Segment boundaries are drawn as vertical lines."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    m = plan["motion"]
    t = np.asarray(m["t"], float)
    segments = m["segments"]
    sites = list(dict.fromkeys([s for seg in segments for s in seg["contacts"]] + list(m["forces"]["sites"])))
    trace = (execution or {}).get("trace") or {}
    colors = {s: f"C{i % 10}" for i, s in enumerate(sites)}
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True,
                                 gridspec_kw={"height_ratios": [max(1.0, 0.35 * len(sites)), 2, 1.3]})
        ax = axes[0]
        for i, s in enumerate(sites):
            spans = [(seg["t0"], seg["t1"] - seg["t0"]) for seg in segments if s in seg["contacts"]]
            ax.broken_barh(spans, (i - 0.35, 0.7), color=colors[s], alpha=0.45)
            if trace and s in trace.get("sites", []):
                j = trace["sites"].index(s)
                tt = np.asarray(trace["t"])
                touch = np.asarray(trace["touching"])[:, j] > 0.5
                ax.plot(tt[touch], np.full(touch.sum(), i), "|", color="k", ms=5, alpha=0.6)
        ax.set_yticks(range(len(sites)), sites)
        ax.set_ylim(-0.6, len(sites) - 0.4)
        ax.set_ylabel("planned (bars)\ntouching (ticks)")
        ax = axes[1]
        normal = np.asarray(m["forces"]["normal"], float).reshape(len(t), -1)
        for j, s in enumerate(m["forces"]["sites"]):
            ax.plot(t, normal[:, j], "--", color=colors.get(s, "k"), lw=1.2, label=f"{s} planned")
        if trace:
            tt = np.asarray(trace["t"])
            real = np.asarray(trace["normal"])
            for j, s in enumerate(trace["sites"]):
                if s in colors and np.any(real[:, j] > 0):
                    ax.plot(tt, real[:, j], "-", color=colors[s], lw=0.9, alpha=0.85, label=f"{s} executed")
        ax.set_ylabel("normal force [N]")
        ax.legend(fontsize=6, ncol=4, loc="upper right")
        ax = axes[2]
        base = np.asarray(m["base_position"], float)
        ax.plot(t, base[:, 2], "--", color="k", label="planned")
        if trace:
            ax.plot(trace["t"], np.asarray(trace["base_position"])[:, 2], "-", color="C3", label="executed")
        ax.set_ylabel("base height [m]")
        ax.set_xlabel("time [s]")
        ax.legend(fontsize=7, loc="lower right")
        for a in axes:
            for seg in segments:
                a.axvline(seg["t0"], color="0.6", lw=0.5)
        if len(segments) <= 12:
            for seg in segments:
                axes[0].text(0.5 * (seg["t0"] + seg["t1"]), len(sites) - 0.45, seg["kind"][:6], ha="center",
                             va="bottom", fontsize=6)
        if execution:
            verdict = "executed" if execution["executed"] else "NOT executed: " + execution["reasons"][0]
            fig.suptitle(f"contact schedule — {verdict}", fontsize=10)
        paths = save(fig, path_stem, formats)
        plt.close(fig)
    return paths


def plot_robustness(block: dict, stem, formats=("png",)) -> list:
    """The robustness table as bars: the worst base deviation of each case [mm], failed cases red
    (hatched when reported, not required), the judged limit dashed."""
    import matplotlib.pyplot as plt

    rows = block["cases"]
    limit = 1e3 * float(block.get("settings", {}).get("max_base_deviation_m", 0.05))
    fig, ax = plt.subplots(figsize=(7.5, 3.2))
    for i, r in enumerate(rows):
        color = "#4c8c4a" if r["executed"] else "#c0392b"
        ax.bar(i, min(1e3 * r["max_base_deviation_m"], 4 * limit), color=color, hatch=None if r["required"] else "//")
    ax.axhline(limit, color="k", ls="--", lw=0.8, label=f"judged limit {limit:.0f} mm")
    ax.set_xticks(range(len(rows)), [r["case"] for r in rows], rotation=35, ha="right", fontsize=8)
    ax.set_ylabel("worst base deviation [mm]")
    st = block.get("settings", {})
    ax.set_title(f"the motion under one perturbation at a time in {st.get('simulator', 'pybullet')}, stabiliser "
                 f"{'on' if st.get('stabiliser') else 'off'} (red: not executed)", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    paths = save(fig, stem, formats)
    plt.close(fig)
    return paths
