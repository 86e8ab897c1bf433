"""The learners. Each module exports a state record, ``init``, ``update`` (one logged iteration),
``policy_of``, ``act_policy``, ``memory_bytes`` and ``first_learning_iteration``;
``rlbench.training`` turns any of them into a chunk or a whole training. ``module_for`` picks
one through the registry (``rlbench.config.algorithms()``, where ``rlbench.register`` adds
algorithms from outside rlbench)."""

from __future__ import annotations


def module_for(algo: str):
    """The module implementing the algorithm named ``algo`` (a key of ``ALGORITHMS``)."""
    from rlbench.config import algorithms

    return algorithms()[algo].load()
