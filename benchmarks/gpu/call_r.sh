# GPU call R (issue 9): the tuned SAC preset's phase profile, training against the physics at
# 128 environments per seed (call N's ran out of its time slice; it gets the whole call here).
#   DEADLINE=575 bash benchmarks/gpu/call_r.sh
. benchmarks/gpu/setup.sh
CAP="env.solver_iterations=4 env.ls_iterations=8"
timeout $(($(left) - 10)) python3 benchmarks/profile.py --presets sac_tuned --seeds 5 \
  --compile-workers 14 --overrides "$CAP" --out $OUT/profile_sac_tuned.json
python3 benchmarks/tables.py $OUT/*.json
