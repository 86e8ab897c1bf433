# GPU call E: tuned PPO on HalfCheetah against the 5-minute target, alone on the GPU (5 seeds x
# 2048 environments, solver capped); then seed scaling of the study presets (1 and 32 seeds in one
# program) and rlbench's PPO against Brax's on the same machine.
#   DEADLINE=575 bash benchmarks/gpu/call_e.sh
. benchmarks/gpu/setup.sh
python3 benchmarks/grid.py --runs benchmarks/runs_gpu_c_cap.txt --work /tmp/grid_e \
  --max-budget $(($(left) - 40)) --out $OUT/grid_e.json
tail -n 3 /tmp/grid_e/*.log
tar czf $OUT/runs_e.tgz -C /tmp/grid_e --exclude=checkpoint .
[ $(left) -gt 60 ] && timeout $(upto 170) python3 benchmarks/seeds.py \
  --presets ppo_study_x32,sac_study --seeds 1,32 --compile-workers 8 --out $OUT/seeds_study.json
[ $(left) -gt 90 ] && timeout $(left) python3 benchmarks/brax_compare.py --algos ppo \
  --steps 1000000 --evals 3 --out $OUT/brax_ppo.json
python3 benchmarks/tables.py $OUT/*.json
