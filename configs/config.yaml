# python -m rlbench.run [algo=ppo|ppo_base|sac] [env=hopper|halfcheetah] [experiment=PRESET] [key=value ...]
# Defaults and types come from rlbench/config/'s dataclasses (rlbench/config/hydra.py registers them as
# hydra's schema); the files here hold only what a group option or a preset changes.
defaults:
  - run_schema
  - _self_
  - algo: ppo
  - env: hopper
  - solver: model        # model (the model files' constraint solver) | capped (4 x 8, GPU presets)
  - experiment: null     # a preset: paper_<algo>_<env>, tuned_<algo>_<env>, brax_sac_<env>, quick
  - optional experiment_algo: ${experiment}_${algo}  # per-algorithm part of a preset, if any
  - override hydra/help: rlbench
  - override hydra/job_logging: none  # rlbench writes its own run.log into the run directory

hydra:
  run:
    dir: ${out_dir}/${now:%Y-%m-%d}/${now:%H-%M-%S}_${algo.name}_${env.name}
  sweep:
    dir: ${out_dir}/${now:%Y-%m-%d}/${now:%H-%M-%S}_sweep
    subdir: ${hydra.job.num}_${algo.name}_${env.name}
  job:
    chdir: false
  output_subdir: null
