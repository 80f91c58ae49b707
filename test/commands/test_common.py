"""commands.common: the JSON text every subcommand prints or writes."""

from __future__ import annotations

import json
import math

import numpy as np

from planetary_monitor.commands import sweep
from planetary_monitor.commands.common import json_text, print_json

DOC = {'a': [1.5, math.nan, math.inf], 'b': np.float64(2.0), 'c': np.arange(3), 'd': (None,)}


def test_json_text_writes_numpy_as_numbers_and_non_finite_floats_as_null():
    text = json_text(DOC)
    assert text.endswith('}\n') and '\n  "a": [' in text
    assert json.loads(text) == {'a': [1.5, None, None], 'b': 2.0, 'c': [0, 1, 2], 'd': [None]}


def test_stdout_and_the_sweep_file_get_the_same_text(capsys, tmp_path):
    print_json(DOC)
    written = sweep.write_json(tmp_path / 'sweep.json', DOC).read_text()
    assert capsys.readouterr().out == written == json_text(DOC)
