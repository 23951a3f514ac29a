"""Fig. 9 (``outcomes.png``): the legend covers no bar, and every part of a bar says its count."""

from __future__ import annotations

import math
from collections import Counter

from matplotlib.backends.backend_agg import FigureCanvasAgg

from sim.experiment import OUTCOMES, Row, outcome_figure


def _row(situation: str, true: int, undetermined: int, false: int) -> Row:
    tests = true + undetermined + false
    return Row(situation, tests, 0, 100.0, 100.0, 100.0, 100.0, 5.0, 0.5,
               {"true": true, "undetermined": undetermined, "false": false, "error": 0}, 0.4)


# the recorded knowledge-driven run's outcomes: full bars, thin parts of 1 in 60, a bar all true
ROWS = [_row("1", 59, 1, 0), _row("2.1", 20, 0, 0), _row("2.2", 19, 0, 1), _row("2.3", 18, 0, 2),
        _row("3.1", 19, 1, 0), _row("3.2", 18, 2, 0), _row("3.3", 18, 0, 2), _row("4", 15, 2, 3)]


def test_the_legend_covers_no_bar() -> None:
    figure = outcome_figure(ROWS)
    renderer = FigureCanvasAgg(figure).get_renderer()
    (ax,) = figure.axes
    legend = ax.get_legend().get_window_extent(renderer)
    bars = [p.get_window_extent(renderer) for p in ax.patches if p.get_height() > 0]
    assert len(bars) == sum(1 for r in ROWS for k in OUTCOMES if r.outcomes[k])
    assert not [b for b in bars if b.overlaps(legend)]


def test_every_part_of_a_bar_says_its_count() -> None:
    figure = outcome_figure(ROWS)
    (ax,) = figure.axes
    texts = [(t.get_text(), t.get_position()) for t in ax.texts]
    expected = Counter(str(r.outcomes[k]) for r in ROWS for k in OUTCOMES if r.outcomes[k])
    assert Counter(text for text, _ in texts) == expected
    # each count stands at the height of its own part of the bar
    for i, row in enumerate(ROWS):
        bottom = 0.0
        for kind in OUTCOMES:
            share = 100.0 * row.outcomes[kind] / row.tests
            if row.outcomes[kind]:
                middle = bottom + share / 2
                assert any(text == str(row.outcomes[kind]) and abs(x - i) < 0.8
                           and math.isclose(y, middle) for text, (x, y) in texts), (row, kind)
            bottom += share
