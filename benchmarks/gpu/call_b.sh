# GPU call B: tuned PPO on HalfCheetah against the 5-minute target (5 seeds x 2048 environments
# in one program; the budget includes compilation); then the study presets at 1, 5 and 32 seeds
# in one program.
. benchmarks/gpu/setup.sh
python3 benchmarks/grid.py --runs benchmarks/runs_gpu_c.txt --work /tmp/grid --out $OUT/grid_c.json
tail -3 /tmp/grid/*.log
tar czf $OUT/runs_c.tgz -C /tmp/grid --exclude=checkpoint .
[ $(left) -gt 60 ] && timeout $(left) python3 benchmarks/seeds.py --presets ppo_study_x32,sac_study \
  --seeds 1,5,32 --compile-workers 8 --out $OUT/seeds_study.json
python3 benchmarks/tables.py $OUT/*.json
