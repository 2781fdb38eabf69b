"""Config flattening within MLflow's limits."""

from __future__ import annotations

from htamp.tracking.params import MAX_PARAM_VALUE, batches, flatten


def test_flatten_dotted_and_indexed() -> None:
    flat = flatten({"a": {"b": 1, "c": [1, 2]}, "t": [{"n": "x"}, {"n": "y"}], "e": {}, "z": None})
    assert flat == {"a.b": "1", "a.c": "[1, 2]", "t.0.n": "x", "t.1.n": "y", "e": "{}", "z": "None"}


def test_long_values_are_cut_to_the_limit() -> None:
    flat = flatten({"k": "x" * (MAX_PARAM_VALUE + 10)})
    assert len(flat["k"]) == MAX_PARAM_VALUE and flat["k"].endswith("(truncated)")


def test_batches_of_at_most_100() -> None:
    params = {f"p{i:03d}": str(i) for i in range(250)}
    chunks = list(batches(params))
    assert [len(c) for c in chunks] == [100, 100, 50]
    assert {k for c in chunks for k in c} == set(params)
