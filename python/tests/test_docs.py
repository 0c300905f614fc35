"""The docstrings' examples run and print what they say (doctest on the
installed package)."""
import doctest

import pytest

import epiflex
import epiflex.dask
import epiflex.tyssue


@pytest.mark.parametrize("module", [epiflex, epiflex.dask, epiflex.tyssue])
def test_the_examples_in_the_docstrings(module):
    r = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert r.failed == 0
    if module is epiflex:
        assert r.attempted >= 20
