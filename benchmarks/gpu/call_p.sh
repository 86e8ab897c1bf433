# GPU call P (issue 9): rlbench's tuned SAC against Brax's sac.train at 409,600 steps (32 whole
# iterations), where compiling (over 120 s for each trainer in call M) is a smaller part of both
# totals than at 200k.
# Call M's rates predict about 190 s for rlbench and 280 s for Brax (a prediction).
#   DEADLINE=580 bash benchmarks/gpu/call_p.sh
. benchmarks/gpu/setup.sh
CAP="env.solver_iterations=4 env.ls_iterations=8"
timeout $(($(left) - 10)) python3 benchmarks/brax_compare.py --algos sac --steps 409600 \
  --evals 3 --overrides "$CAP" --out $OUT/brax_sac_400k.json
python3 benchmarks/tables.py $OUT/*.json
