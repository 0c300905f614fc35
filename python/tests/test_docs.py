"""The docstrings' examples, and those of docs/python.md and the README, run
and print what they say (doctest on the installed package)."""
import doctest
import pathlib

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


@pytest.mark.parametrize("page,least", [("docs/python.md", 20), ("README.md", 5)])
def test_the_examples_of_the_python_page_and_the_readme(page, least):
    """The pages' examples run and print what the pages say."""
    path = pathlib.Path(__file__).resolve().parents[2] / page
    r = doctest.testfile(
        str(path),
        module_relative=False,
        optionflags=doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS,
    )
    assert r.failed == 0 and r.attempted >= least
