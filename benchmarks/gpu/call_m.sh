# GPU call M (issue 9, what calls J to L left): rlbench's tuned SAC against Brax's sac.train, the
# study PPO preset's phase profile (training against the physics at its batch), and one
# iteration of the strict one-environment study PPO at 5 seeds (its grid time, extrapolated).
#   DEADLINE=575 bash benchmarks/gpu/call_m.sh
. benchmarks/gpu/setup.sh
CAP="env.solver_iterations=4 env.ls_iterations=8"
timeout $(upto 330) python3 benchmarks/brax_compare.py --algos sac --steps 300000 --evals 3 \
  --overrides "$CAP" --out $OUT/brax_sac.json
[ $(left) -gt 150 ] && timeout $(upto 200) python3 benchmarks/profile.py --presets ppo_study_x32 \
  --seeds 5 --compile-workers 8 --overrides "$CAP" --out $OUT/profile_ppo_study.json
[ $(left) -gt 100 ] && timeout $(($(left) - 10)) python3 benchmarks/seeds.py --presets ppo_study \
  --seeds 5 --iterations 1 --repeats 2 --overrides "$CAP" --out $OUT/seeds_ppo_strict.json
python3 benchmarks/tables.py $OUT/*.json
