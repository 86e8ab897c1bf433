# GPU call K (issue 9): rlbench's PPO and SAC against Brax's ppo.train and sac.train at the tuned
# presets' hyperparameters, same environment (rlbench's MJX HalfCheetah, solver capped at 4x8),
# same device, same env steps, one process each.
#   DEADLINE=580 bash benchmarks/gpu/call_k.sh
. benchmarks/gpu/setup.sh
CAP="env.solver_iterations=4 env.ls_iterations=8"
timeout $(upto 300) python3 benchmarks/brax_compare.py --algos ppo --steps 5000000 --evals 4 \
  --overrides "$CAP" --out $OUT/brax_ppo.json
[ $(left) -gt 120 ] && timeout $(($(left) - 10)) python3 benchmarks/brax_compare.py --algos sac \
  --steps 300000 --evals 4 --overrides "$CAP" --out $OUT/brax_sac.json
python3 benchmarks/tables.py $OUT/*.json
