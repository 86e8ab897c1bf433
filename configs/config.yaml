# python -m rlbench.run algo=ppo|ppo_base|sac env=hopper|halfcheetah [experiment=NAME] [key=value ...]
defaults:
  - _self_
  - algo: ppo            # ppo (GAE + minibatches) | ppo_base (returns-to-go, the study's base PPO) | sac
  - env: hopper          # hopper | halfcheetah (Gymnasium v4 semantics on MJX)
  - experiment: null     # a preset: paper_<algo>_<env>, tuned_<algo>_<env>, quick
  - optional experiment_algo: ${experiment}_${algo}  # per-algorithm part of a preset, if any

seeds: 5                 # independent trials, all in one vmapped XLA program
seed: 0                  # base key; trial i uses fold_in(PRNGKey(seed), i)
devices: all             # devices the seeds are split over (jax.sharding): all, or a count
total_steps: 1000000     # environment steps per trial
chunk_iterations: 0      # iterations per jitted chunk between progress updates (0 = 20 to 80 equal chunks where a divisor allows)
checkpoint_every: 1      # chunks between checkpoints (0 = only at the end)
out_dir: runs            # run directories go under here
resume: null             # a run directory to continue from its last checkpoint
matmul_precision: highest  # highest | default (TF32 on GPUs hurts RL; keep highest unless measured)

hydra:
  run:
    dir: ${out_dir}/${now:%Y-%m-%d}/${now:%H-%M-%S}_${algo.name}_${env.name}
  sweep:
    dir: ${out_dir}/${now:%Y-%m-%d}/${now:%H-%M-%S}_sweep
    subdir: ${hydra.job.num}_${algo.name}_${env.name}
  job:
    chdir: false
  output_subdir: null
  help:
    app_name: rlbench
    header: "rlbench: PPO and SAC on MJX Hopper/HalfCheetah, all seeds in one XLA program"
    footer: "Every algorithm option has a one-line comment in configs/algo/<algo>.yaml."
    template: |-
      ${hydra.help.header}

      python -m rlbench.run [group=option ...] [key=value ...]   (-m for a sweep: algo=ppo,sac)

      Groups:
        algo        ppo (GAE, minibatches) | ppo_base (returns-to-go, study's base PPO) | sac
        env         hopper | halfcheetah (Gymnasium v4 on MJX) | pointmass (probe task for tests)
        experiment  paper_{ppo,ppo_base,sac}_{hopper,halfcheetah} | tuned_{ppo,sac}_{hopper,halfcheetah} | quick

      Run options:
        seeds=5              independent trials, all in one vmapped program
        seed=0               base key; trial i uses fold_in(PRNGKey(seed), i)
        devices=all          devices the seeds are split over (all, or a count; seeds must divide)
        total_steps=1000000  environment steps per trial
        chunk_iterations=0   iterations per jitted chunk between progress lines (0 = 20 to 80 equal chunks where a divisor allows)
        checkpoint_every=1   chunks between checkpoints (0 = only at the end)
        out_dir=runs         where run directories go
        resume=RUN_DIR       continue a run from its last checkpoint
        matmul_precision=highest  GPU matmul precision (highest avoids TF32)
        env.model=gymnasium  gymnasium (Gymnasium's model files) | brax (Brax's ports)

      Current configuration (algo.* and env.* keys are overridable the same way):

      $CONFIG
      ${hydra.help.footer}
