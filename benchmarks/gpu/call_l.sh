# GPU call L (issue 9, what call K could not fit): rlbench's tuned PPO against Brax's ppo.train at
# 1M steps, then the seed scaling of the study SAC preset (1..32 seeds).
#   DEADLINE=560 bash benchmarks/gpu/call_l.sh
. benchmarks/gpu/setup.sh
CAP="env.solver_iterations=4 env.ls_iterations=8"
timeout $(upto 300) python3 benchmarks/brax_compare.py --algos ppo --steps 1000000 --evals 3 \
  --overrides "$CAP" --out $OUT/brax_ppo.json
[ $(left) -gt 100 ] && timeout $(($(left) - 10)) python3 benchmarks/seeds.py --presets sac_study \
  --seeds 1,8,32 --iterations 1 --compile-workers 3 --overrides "$CAP" --out $OUT/seeds_sac_study.json
python3 benchmarks/tables.py $OUT/*.json
