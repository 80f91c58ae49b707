"""planetary_monitor.docstrings.fill_doc: shared numpydoc fragments put into docstrings."""

from __future__ import annotations

import inspect

import pytest

from planetary_monitor.docstrings import fill_doc
from planetary_monitor.dsp import gear_indicators, spectrum

PARTS = {'xy': 'x, y : float\n    Coordinates [m].\n', 'z': 'z : int\n    Count.'}


def test_a_placeholder_line_becomes_the_fragment_indented_as_it_was():
    @fill_doc(PARTS)
    def f(x, y, z):
        """Do it.

        Parameters
        ----------
        {xy}
        {z}

        Returns
        -------
        float
            The {xy} in a sentence stays as written.
        """

    assert inspect.getdoc(f) == (
        'Do it.\n\nParameters\n----------\nx, y : float\n    Coordinates [m].\n'
        'z : int\n    Count.\n\nReturns\n-------\nfloat\n'
        '    The {xy} in a sentence stays as written.'
    )


def test_an_unknown_placeholder_is_an_error_at_definition():
    with pytest.raises(KeyError, match='no docstring fragment'):

        @fill_doc(PARTS)
        def g(a):
            """Do it.

            Parameters
            ----------
            {typo}
            """


def test_a_function_without_docstring_is_left_alone():
    def h():
        pass

    assert fill_doc(PARTS)(h) is h and h.__doc__ is None


@pytest.mark.parametrize(
    'func',
    [
        spectrum.amplitude_spectrum,
        spectrum.power_spectral_density,
        spectrum.amplitude_spectral_density,
        gear_indicators.fm4,
        gear_indicators.mesh_envelope,
    ],
)
def test_the_shared_sections_reach_the_documented_functions(func):
    doc = inspect.getdoc(func)
    assert '{' + 'welch_parameters}' not in doc and '{avg_' not in doc
    assert '\nParameters\n----------\n' in doc
