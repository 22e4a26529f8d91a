"""Figures, one function per figure; matplotlib is imported inside each function."""
__all__ = ["STYLE", "save"]

STYLE = {"figure.dpi": 120, "font.size": 9, "axes.grid": True, "grid.alpha": 0.3, "savefig.bbox": "tight"}


def save(fig, path_stem, formats=("png", "pdf")) -> list:
    """Write ``fig`` as ``path_stem.<fmt>`` for each format; returns the paths."""
    from pathlib import Path

    stem = Path(path_stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    out = []
    for fmt in formats:
        p = stem.with_suffix(f".{fmt}")
        fig.savefig(p)
        out.append(p)
    return out
