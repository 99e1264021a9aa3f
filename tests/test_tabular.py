"""Tabular Q and Dyna-Q at 10^6 actions: picking among untried pairs costs O(log stored), and
gives the dense row's action with the same random draws, ties and all."""

from __future__ import annotations

import numpy as np
import pytest

from cogarch.rl import StateEncoding, epsilon_greedy, state_key
from cogarch.agents.tabular import StateKeys, TrackedRow, choose, visible_max
from cogarch.world import Observation


def _rows(n: int, initial: float, rng: np.random.Generator) -> tuple[np.ndarray, TrackedRow]:
    dense, tracked = np.full(n, initial), TrackedRow(initial)
    levels = [initial, initial - 1.0, initial + 1.0, 0.25, 0.5]
    for _ in range(int(rng.integers(0, 3 * n))):
        a = int(rng.integers(n))
        v = levels[int(rng.integers(len(levels)))] if rng.random() < 0.7 else float(rng.random())
        dense[a] = v
        tracked[a] = v
    return dense, tracked


@pytest.mark.parametrize("initial", [10.0, 0.0, 0.5])
def test_choose_and_max_match_the_dense_row_draw_for_draw(initial):
    rng = np.random.default_rng(7)
    for trial in range(400):
        n = int(rng.integers(1, 40))
        dense, tracked = _rows(n, initial, rng)
        if trial % 2:  # a stage: all pairs visible, or a subset holding every stored one
            actions = np.arange(n, dtype=np.int64)
        else:
            keep = set(tracked.values) | set(rng.choice(n, size=int(rng.integers(1, n + 1))))
            actions = np.array(sorted(keep), dtype=np.int64)
        mask = np.zeros(n, dtype=bool)
        mask[actions] = True
        for eps in (0.0, 0.3):
            seed = int(rng.integers(2**32))
            a, b = np.random.default_rng(seed), np.random.default_rng(seed)
            want = epsilon_greedy(dense[actions], actions, epsilon=eps, rng=a)
            assert choose(tracked, actions, mask, epsilon=eps, rng=b) == want
            assert a.bit_generator.state == b.bit_generator.state
            assert visible_max(tracked, actions, mask) == dense[actions].max()
            assert visible_max(tracked, actions, None) == dense[actions].max()


def test_a_stored_pair_out_of_view_takes_the_general_path():
    row, dense = TrackedRow(1.0), np.full(6, 1.0)
    row[5] = dense[5] = 0.5  # stored, then a mask where 5 is hidden
    actions = np.array([0, 2, 3], dtype=np.int64)
    mask = np.isin(np.arange(6), actions)
    assert not row.untried_max(actions, mask)
    a, b = np.random.default_rng(1), np.random.default_rng(1)
    assert choose(row, actions, mask, epsilon=0.0, rng=a) == epsilon_greedy(
        dense[actions], actions, epsilon=0.0, rng=b
    )


def test_an_untried_pick_at_a_million_pairs_reads_only_the_stored_values(monkeypatch):
    row = TrackedRow(10.0)
    for a in range(0, 10**6, 1000):
        row[a] = 1.0
    actions = np.arange(10**6, dtype=np.int64)
    mask = np.ones(10**6, dtype=bool)

    def dense_read(self: TrackedRow, actions: np.ndarray) -> np.ndarray:
        raise AssertionError("read the row over every visible action")

    monkeypatch.setattr(TrackedRow, "over", dense_read)
    picks = {choose(row, actions, mask, epsilon=0.0, rng=np.random.default_rng(s))[0]
             for s in range(50)}
    assert len(picks) > 40 and not any(p % 1000 == 0 for p in picks)
    assert visible_max(row, actions, mask) == 10.0


def test_state_keys_are_the_encodings_bytes_with_the_availability_part_reused():
    rng = np.random.default_rng(0)
    values = [0.0, 1.0, 0.2, 0.19999999999999998, 0.9999999, 2.0, 1.5, 3.0, *rng.random(50)]
    encodings = [StateEncoding(bins=b) for b in (1, 2, 5, 7, 1000)] + [
        StateEncoding(bins=5, readings=r, pain_max=caps, pain_bins=pb)
        for r in ("all", "pains", "availability")
        for caps in (None, (1.0, 1.0), (3.0, 2.0))
        for pb in (None, 5, 3)
    ]
    for enc in encodings:
        keys = StateKeys(enc)
        avail = tuple(rng.choice(values, size=20))
        for _ in range(100):
            if rng.random() < 0.3:
                avail = tuple(rng.choice(values, size=20))
            obs = Observation(0, tuple(rng.choice(values, size=2)), avail, None)  # type: ignore[arg-type]
            assert keys(obs) == enc.key(obs) == keys(obs), enc
    assert StateEncoding(bins=4).key(obs) == state_key(obs, bins=4)




def _numpy_key(enc: StateEncoding, obs: Observation) -> bytes:
    """The encoding's key as cogarch 0.2 computed it, all in numpy (the reference bytes)."""
    n_r, bins = len(obs.availability), enc.bins
    scale = None if enc.scale is None else np.asarray(enc.scale)
    pb = bins if enc.pain_bins is None else enc.pain_bins

    def part(x: np.ndarray, b: int) -> bytes:
        return np.minimum(np.maximum(x * b, 0.0), b - 1).astype(np.int16).tobytes()

    pains = np.array(obs.pains, dtype=float)
    if scale is not None:
        pains = pains / scale
    avail = np.array(obs.availability, dtype=float)
    if enc.readings == "pains":
        return part(pains, pb)
    if enc.readings == "availability":
        return part(avail, bins)
    if pb == bins:
        return part(np.concatenate((avail, pains)), bins)
    x = np.concatenate((avail * bins, pains * pb))
    x[:n_r] = np.minimum(np.maximum(x[:n_r], 0.0), bins - 1)
    x[n_r:] = np.minimum(np.maximum(x[n_r:], 0.0), pb - 1)
    return x.astype(np.int16).tobytes()


def test_the_one_binning_gives_the_numpy_bytes():
    rng = np.random.default_rng(1)
    values = [0.0, 1.0, 0.2, 0.19999999999999998, 0.9999999, 2.0, 1.5, 3.0, *rng.random(50)]
    for enc in [StateEncoding(bins=b) for b in (1, 2, 5, 7, 1000)] + [
        StateEncoding(bins=5, readings=r, pain_max=caps, pain_bins=pb)
        for r in ("all", "pains", "availability")
        for caps in (None, (1.0, 1.0), (3.0, 2.0))
        for pb in (None, 5, 3)
    ]:
        for size in (3, 16, 17, 40):  # both sides of the plain-Python bound
            obs = Observation(0, tuple(rng.choice(values, size=2)),
                              tuple(rng.choice(values, size=size)), None)  # type: ignore[arg-type]
            assert enc.key(obs) == _numpy_key(enc, obs), (enc, size)
