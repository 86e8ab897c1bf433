"""TD3 (Fujimoto et al. 2018) as a package of its own, registered with rlbench from outside it.

  PYTHONPATH=examples RLBENCH_ALGORITHMS=rlbench_td3 python -m rlbench.run algo=td3 env=hopper

Importing this package registers ``algo=td3``; rlbench imports it for every process of a run
or study when RLBENCH_ALGORITHMS names it (or when an installed package declares it as an
entry point of group ``rlbench.algorithms``). docs/extending.md walks through it.
"""

import rlbench
from rlbench_td3.td3 import TD3Config

# experiment=quick's sizes for TD3 (the built-in algorithms' are configs/experiment_algo/): a
# smoke run of the whole pipeline in a few minutes on a CPU, as for SAC
QUICK = {
    "total_steps": 4000,
    "algo.num_envs": 4,
    "algo.batch_size": 64,
    "algo.buffer_size": 10000,
    "algo.warmup_steps": 1000,
    "algo.log_every": 500,
    "algo.actor_hidden": [64, 64],
    "algo.critic_hidden": [64, 64],
    "algo.eval_every": 4,
    "algo.eval_episodes": 2,
}

rlbench.register(
    "td3",
    TD3Config,
    "rlbench_td3.td3",
    label="TD3",
    sizes=("num_envs", "buffer_size"),
    quick=QUICK,
)
