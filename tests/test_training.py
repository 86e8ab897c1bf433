"""The iteration scan: which iterations evaluate, whole or in chunks."""

import jax.numpy as jnp
import numpy as np
import pytest

from rlbench.training import scan_iterations


def count_update(state, i):
    """A stand-in iteration that counts: the state is how many iterations have run."""
    return state + 1, {"iteration": i}


def eval_of_count(state, i):
    return state * 10.0


def evaluated(start, num, eval_every, total):
    state, m = scan_iterations(
        count_update, eval_of_count, jnp.int32(start), start, num, eval_every, total
    )
    ev = np.asarray(m["eval_return"])
    return int(state), {
        int(i): float(e) for i, e in zip(m["iteration"], ev, strict=True) if np.isfinite(e)
    }


@pytest.mark.parametrize(
    "eval_every,total,expected",
    [
        (3, 7, {2: 30.0, 5: 60.0, 6: 70.0}),  # the last iteration evaluates though 7 % 3 != 0
        # 488 = 8 x 61: the 8th periodic evaluation is the last iteration, no extra one
        (61, 488, {k: 10.0 * (k + 1) for k in range(60, 488, 61)}),
        (10, 488, {**{k: 10.0 * (k + 1) for k in range(9, 488, 10)}, 487: 4880.0}),
    ],
)
def test_evaluates_every_kth_and_the_last(eval_every, total, expected):
    state, ev = evaluated(0, total, eval_every, total)
    assert state == total
    assert ev == expected


def test_chunks_evaluate_like_one_scan():
    """A run split into chunks (as rlbench.run does for checkpoints) evaluates at the same
    iterations, the last included, as the same run in one scan."""
    whole = evaluated(0, 23, 5, 23)[1]
    chunked = {}
    for start in range(0, 23, 8):
        chunked.update(evaluated(start, min(8, 23 - start), 5, 23)[1])
    assert chunked == whole
    assert sorted(whole) == [4, 9, 14, 19, 22]
