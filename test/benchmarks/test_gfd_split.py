"""How ``benchmarks/detection_eval.py`` splits a SpectraQuest recording into learning and
held-out windows (no recording read)."""

from __future__ import annotations

from types import SimpleNamespace

from benchmark_modules import load_benchmark

de = load_benchmark('detection_eval')


def _window(start: float, *, steady: bool, compared: bool):
    values = (('rms', '3.2'), ('baseline_rms', '3.1')) if compared else (('rms', '3.2'),)
    level = SimpleNamespace(name='planetary_monitor: vibration level', values=values)
    return SimpleNamespace(
        start_s=start, end_s=start + 0.69, window=SimpleNamespace(steady=steady), statuses=[level]
    )


def test_a_window_paused_after_the_learning_is_held_out_not_learning():
    # 3 learning windows (one paused among them), then compared ones, one paused later
    w = [
        _window(0.0, steady=True, compared=False),
        _window(0.17, steady=False, compared=False),  # paused while learning
        _window(0.34, steady=True, compared=False),
        _window(0.51, steady=True, compared=False),
    ]
    w += [_window(0.68 + 0.17 * i, steady=True, compared=True) for i in range(10)]
    w[9] = _window(w[9].start_s, steady=False, compared=False)  # paused after the learning
    learning, held = de.learning_and_held_out(w)
    assert [x.start_s for x in learning] == [0.0, 0.34, 0.51]
    # held out: from the end of the last learning window (0.51 + 0.69 = 1.2 s) on
    assert [x.start_s for x in held] == [x.start_s for x in w if x.start_s >= 1.2]
    assert w[9] in held and w[9] not in learning


def test_a_recording_never_compared_has_no_held_out_window():
    w = [_window(0.17 * i, steady=True, compared=False) for i in range(6)]
    learning, held = de.learning_and_held_out(w)
    assert len(learning) == 6 and held == []
