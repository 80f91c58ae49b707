"""Hostile recording files (issue 14 probe): a pickled NPY is refused, never unpickled."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from planetary_monitor.errors import SourceError
from planetary_monitor.sources.files import FileSource


class _Boom:
    def __reduce__(self):
        return (open, ('/nonexistent/should-never-be-opened', 'w'))


@pytest.mark.parametrize('suffix', ['.npy', '.npz'])
def test_pickled_arrays_are_refused(tmp_path, suffix):
    path = tmp_path / f'rec{suffix}'
    obj = np.array([_Boom(), 1.0], dtype=object)
    if suffix == '.npy':
        np.save(path, obj, allow_pickle=True)
    else:
        np.savez(path, samples=obj)
    with pytest.raises(SourceError) as info:
        FileSource(path, sample_rate_hz=1000.0)
    assert str(path) in str(info.value) and '\n' not in str(info.value)


def test_the_pickle_really_would_run(tmp_path):
    # The file above is a real pickle bomb: loading it with pickles allowed calls open().
    path = tmp_path / 'rec.npy'
    np.save(path, np.array([_Boom()], dtype=object), allow_pickle=True)
    with pytest.raises((FileNotFoundError, pickle.UnpicklingError, OSError)):
        np.load(path, allow_pickle=True)
