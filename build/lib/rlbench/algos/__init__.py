"""The learners. Each module exports a state record, ``init``, ``update`` (one logged iteration),
``policy_of``, ``act_policy`` and ``memory_bytes``; ``rlbench.training`` turns any of them into a
chunk or a whole training. ``module_for`` picks one through the table of algorithms
(``rlbench.config.ALGORITHMS``)."""

from __future__ import annotations


def module_for(algo: str):
    """The module implementing the algorithm named ``algo`` (a key of ``ALGORITHMS``)."""
    from rlbench.config import ALGORITHMS

    return ALGORITHMS[algo].load()
