"""The paper's Table I (Senden et al., RA-L 2023), read from the data file shipped beside the code.

``sim/data/paper_table1.csv`` holds the results on the real mock-up, one row per situation; the
experiment prints them beside ours and the calibration compares Skill A with them.

Example:
    >>> row = paper_rows()["2.1"]
    >>> row["precision_a"], row["recall_a"], row["viewpoints_mean"]
    (98.0, 67.0, 7.6)
"""

from __future__ import annotations

import csv
from pathlib import Path

PAPER_TABLE = Path(__file__).resolve().parent / "data" / "paper_table1.csv"


def paper_rows() -> dict[str, dict[str, float]]:
    """The paper's Table I by situation name; each row's columns as numbers (percent, counts)."""
    lines = [line for line in PAPER_TABLE.read_text().splitlines() if not line.startswith("#")]
    return {r["situation"]: {k: float(v) for k, v in r.items() if k != "situation"}
            for r in csv.DictReader(lines)}
