"""TD3 (Fujimoto et al. 2018) as a package of its own, registered with rlbench from outside it.

  PYTHONPATH=examples RLBENCH_ALGORITHMS=rlbench_td3 python -m rlbench.run algo=td3 env=hopper

Importing this package registers ``algo=td3``; rlbench imports it for every process of a run
or study when RLBENCH_ALGORITHMS names it (or when an installed package declares it as an
entry point of group ``rlbench.algorithms``). docs/extending.md walks through it.
"""

import rlbench
from rlbench_td3.td3 import TD3Config

rlbench.register(
    "td3", TD3Config, "rlbench_td3.td3", label="TD3", sizes=("num_envs", "buffer_size")
)
