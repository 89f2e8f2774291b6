"""SequenceReplayBuffer: windows, padding, masks, the next-window shift, wrap-around, terminated vs truncated."""
from __future__ import annotations

import numpy as np
import pytest

from drl_nav.agents.replay import SequenceReplayBuffer


def state(step: int, dim: int = 3) -> np.ndarray:
    """A state that encodes its global step (+1, so that zero padding is distinguishable)."""
    return np.full(dim, step + 1, dtype=np.float32)


def fill(buffer: SequenceReplayBuffer, episode_lengths, start: int = 0, timeout_last: bool = False) -> int:
    """Add episodes of the given lengths; the last transition of each is terminated (or truncated)."""
    step = start
    for length in episode_lengths:
        for i in range(length):
            last = i == length - 1
            buffer.add(state(step), np.array([step, -step], dtype=np.float32), float(step), state(step + 1),
                       terminated=last and not timeout_last, truncated=last and timeout_last)
            step += 1
    return step


def decode(window: np.ndarray) -> list:
    return [int(v) - 1 if v else None for v in window[:, 0]]


def sample_all(buffer, history, n=256, seed=0):
    return buffer.sample(n, history, np.random.default_rng(seed))


def test_window_ends_at_sampled_step_and_next_window_is_shifted():
    buffer = SequenceReplayBuffer(100, 3, 2)
    fill(buffer, [30])
    s = sample_all(buffer, 4)
    for b in range(len(s.action)):
        t = int(s.action[b, 0])
        assert decode(s.obs[b])[-1] == t
        assert s.reward[b] == t
        expected = [t - 3 + i if t - 3 + i >= 0 else None for i in range(4)]
        assert decode(s.obs[b]) == expected
        assert decode(s.next_obs[b]) == expected[1:] + [t + 1]
        np.testing.assert_array_equal(s.obs_mask[b], [v is not None for v in expected])
        np.testing.assert_array_equal(s.next_mask[b], [v is not None for v in expected[1:] + [t + 1]])


def test_windows_never_cross_episode_boundaries_and_are_zero_padded():
    buffer = SequenceReplayBuffer(100, 3, 2)
    fill(buffer, [5, 2, 6])  # episodes start at steps 0, 5, 7
    starts = [0, 5, 7]
    s = sample_all(buffer, 4)
    for b in range(len(s.action)):
        t = int(s.action[b, 0])
        first = max(x for x in starts if x <= t)
        steps = decode(s.obs[b])
        assert all(v is None or first <= v <= t for v in steps)
        assert steps.count(None) == max(0, 3 - (t - first))
        assert np.all(s.obs[b][s.obs_mask[b] == 0] == 0)  # padding holds zeros
        assert s.obs_mask[b, -1] == 1 and s.next_mask[b, -1] == 1
        # Left padding: the valid steps are a suffix.
        valid = s.obs_mask[b].astype(bool)
        assert not np.any(valid[:-1] & ~valid[1:])


def test_episode_start_window_has_one_valid_state():
    buffer = SequenceReplayBuffer(10, 3, 2)
    fill(buffer, [1, 3])
    s = sample_all(buffer, 5)
    starts = s.action[:, 0] == 1  # step 1 is the first of the second episode
    assert starts.any()
    np.testing.assert_array_equal(s.obs_mask[starts][0], [0, 0, 0, 0, 1])
    np.testing.assert_array_equal(s.next_mask[starts][0], [0, 0, 0, 1, 1])


def test_timeout_is_truncated_not_terminated():
    buffer = SequenceReplayBuffer(20, 3, 2)
    fill(buffer, [4], timeout_last=True)
    fill(buffer, [4], start=4)
    s = sample_all(buffer, 2)
    t = s.action[:, 0].astype(int)
    assert np.all(s.truncated[t == 3] == 1) and np.all(s.terminated[t == 3] == 0)
    assert np.all(s.terminated[t == 7] == 1) and np.all(s.truncated[t == 7] == 0)
    assert np.all(s.terminated[(t != 3) & (t != 7)] == 0)
    # A truncation still starts a new episode for the windows.
    after = s.obs_mask[t == 4]
    assert after.size and np.all(after[:, 0] == 0)


def test_ring_wrap_around_never_reaches_overwritten_data():
    buffer = SequenceReplayBuffer(10, 3, 2)
    total = fill(buffer, [25])  # one long episode, the buffer holds steps 15..24
    assert len(buffer) == 10 and buffer.total_added == total
    s = sample_all(buffer, 6, n=512)
    t = s.action[:, 0].astype(int)
    assert t.min() == 15 and t.max() == 24
    for b in range(len(t)):
        steps = [v for v in decode(s.obs[b]) if v is not None]
        assert steps == list(range(max(15, t[b] - 5), t[b] + 1))


def test_sampling_is_reproducible_with_a_seeded_generator():
    buffer = SequenceReplayBuffer(50, 3, 2)
    fill(buffer, [7, 9, 20])
    a, b = sample_all(buffer, 4, seed=3), sample_all(buffer, 4, seed=3)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)


def test_state_dict_round_trip_including_wrapped_ring():
    buffer = SequenceReplayBuffer(8, 3, 2)
    fill(buffer, [5, 6])
    copy = SequenceReplayBuffer(8, 3, 2)
    copy.load_state_dict(buffer.state_dict())
    for x, y in zip(sample_all(buffer, 3, seed=1), sample_all(copy, 3, seed=1)):
        np.testing.assert_array_equal(x, y)
    fill(buffer, [2], start=11)
    fill(copy, [2], start=11)  # the episode counter was restored too
    for x, y in zip(sample_all(buffer, 3, seed=2), sample_all(copy, 3, seed=2)):
        np.testing.assert_array_equal(x, y)
    with pytest.raises(ValueError, match="capacity"):
        SequenceReplayBuffer(9, 3, 2).load_state_dict(buffer.state_dict())


def test_empty_buffer_cannot_be_sampled():
    with pytest.raises(ValueError):
        sample_all(SequenceReplayBuffer(4, 3, 2), 2)
