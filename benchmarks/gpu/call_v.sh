# GPU call V (issue 9): the tuned SAC preset as it stands since session 23 (the study's
# hyperparameters at 64 environments x 64 updates per vectorised step, `sac_study_x64`): its phase
# profile and training against the physics at the same batch (5 seeds), then its seed scaling at
# 1, 8 and 32 seeds in one program. seeds.py writes its JSON after every row, so a deadline keeps
# the rows already timed.
#   DEADLINE=580 bash benchmarks/gpu/call_v.sh
. benchmarks/gpu/setup.sh
CAP="env.solver_iterations=4 env.ls_iterations=8"
timeout $(upto 260) python3 benchmarks/profile.py --presets sac_study_x64 --seeds 5 \
  --compile-workers 14 --overrides "$CAP" --out $OUT/profile_sac_study_x64.json
[ $(left) -gt 120 ] && timeout $(($(left) - 10)) python3 benchmarks/seeds.py \
  --presets sac_study_x64 --seeds 1,8,32 --compile-workers 3 --overrides "$CAP" \
  --out $OUT/seeds_sac_study_x64.json
python3 benchmarks/tables.py $OUT/*.json
