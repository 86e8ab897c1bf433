# GPU call M (issue 9, what calls J to L left): rlbench's tuned SAC against Brax's sac.train,
# then one iteration of the strict one-environment study PPO at 5 seeds (for the grid target:
# its 1M-step time, extrapolated from the iteration time and said so).
#   DEADLINE=575 bash benchmarks/gpu/call_m.sh
. benchmarks/gpu/setup.sh
CAP="env.solver_iterations=4 env.ls_iterations=8"
timeout $(upto 380) python3 benchmarks/brax_compare.py --algos sac --steps 200000 --evals 3 \
  --overrides "$CAP" --out $OUT/brax_sac.json
[ $(left) -gt 100 ] && timeout $(($(left) - 10)) python3 benchmarks/seeds.py --presets ppo_study \
  --seeds 5 --iterations 1 --repeats 2 --overrides "$CAP" --out $OUT/seeds_ppo_strict.json
python3 benchmarks/tables.py $OUT/*.json
