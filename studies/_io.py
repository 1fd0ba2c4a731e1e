"""Writing study outputs: flat CSV tables with a header row."""

from __future__ import annotations

import csv
from pathlib import Path


def write_csv(path: Path, rows: list[dict], columns: tuple[str, ...] | None = None) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    columns = columns or tuple(rows[0]) if rows else ()
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(columns), extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.10g}" if isinstance(v, float) else v) for k, v in r.items()})
    return path


def write_tables(
    out_dir: Path,
    name: str,
    rows: list[dict],
    columns: tuple[str, ...],
    summary: dict | None = None,
) -> list[Path]:
    """``name.csv`` (and ``name_summary.json`` when there is a summary) in ``out_dir``."""
    import json

    paths = [write_csv(Path(out_dir) / f"{name}.csv", rows, columns)]
    if summary is not None:
        paths.append(Path(out_dir) / f"{name}_summary.json")
        paths[-1].write_text(json.dumps(summary, indent=2, default=float))
    return paths


def save_figure(fig, path: Path, rect: tuple[float, float, float, float] | None = None) -> Path:
    """Lay out (within ``rect`` of the figure, leaving the rest to a figure legend), write (PNG, 130 dpi) and
    close a matplotlib figure."""
    import matplotlib.pyplot as plt

    fig.tight_layout(rect=rect)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path
