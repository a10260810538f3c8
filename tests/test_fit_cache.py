"""The capsule-fit cache on disk: the same bits as a fresh fit, robust to bad entries."""

from __future__ import annotations

import numpy as np
import pytest

from wrenchplan.collision import capsule_fit
from wrenchplan.io import fit_cache


@pytest.fixture
def folder(tmp_path, monkeypatch):
    monkeypatch.setenv(fit_cache.ENV, str(tmp_path / "cache"))
    return tmp_path / "cache"


def points(seed=0, n=40):
    rng = np.random.default_rng(seed)
    return rng.normal(0, 1, (n, 3)) * [0.03, 0.04, 0.12]


def counting_fit():
    calls = []

    def fit(V):
        calls.append(len(V))
        f = capsule_fit.fit_capsule(V)
        return f.a, f.b, f.radius
    return fit, calls


def test_a_cached_fit_is_the_same_bits_and_is_not_refitted(folder):
    V = points()
    fit, calls = counting_fit()
    first = fit_cache.cached_fit(V, ("t",), fit)
    second = fit_cache.cached_fit(V, ("t",), fit)
    assert calls == [len(V)]
    fresh = capsule_fit.fit_capsule(V)
    for x, y in zip((first, second), (fresh, fresh)):
        np.testing.assert_array_equal(x[0], y.a)
        np.testing.assert_array_equal(x[1], y.b)
        assert x[2] == y.radius
    assert len(list((folder / "capsules").glob("*.json"))) == 1
    # other vertices or other tags are other entries
    fit_cache.cached_fit(V, ("other version",), fit)
    fit_cache.cached_fit(points(1), ("t",), fit)
    assert len(calls) == 3


def test_a_corrupt_entry_is_refitted_and_replaced(folder):
    V = points()
    fit, calls = counting_fit()
    fit_cache.cached_fit(V, ("t",), fit)
    (entry,) = (folder / "capsules").glob("*.json")
    entry.write_text('{"a": ["0x1p0"], "b": 3')
    again = fit_cache.cached_fit(V, ("t",), fit)
    assert len(calls) == 2 and again[2] == capsule_fit.fit_capsule(V).radius
    assert fit_cache.load_fit(entry.stem, folder) is not None  # rewritten


def test_an_unwritable_cache_folder_is_skipped(tmp_path, monkeypatch):
    blocker = tmp_path / "not_a_folder"
    blocker.write_text("x")
    monkeypatch.setenv(fit_cache.ENV, str(blocker))
    fit, calls = counting_fit()
    a, b, r = fit_cache.cached_fit(points(), ("t",), fit)
    assert calls and r == capsule_fit.fit_capsule(points()).radius
    assert not list(tmp_path.glob("**/*.tmp"))


def test_the_cache_can_be_turned_off(monkeypatch, tmp_path):
    monkeypatch.setenv(fit_cache.ENV, "off")
    assert fit_cache.cache_dir() is None
    monkeypatch.delenv(fit_cache.ENV)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert fit_cache.cache_dir() == tmp_path / "wrenchplan"
