"""The learners. Each module exports a state record, ``init``, ``update``, ``make_chunk`` and
``make_train``; ``module_for`` picks one by the command line's algorithm name."""

from __future__ import annotations


def module_for(algo: str):
    from rlbench.algos import ppo, sac

    return {"ppo": ppo, "ppo_base": ppo, "sac": sac}[algo]
