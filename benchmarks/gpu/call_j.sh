# GPU call J (issue 9): seed scaling of the study and tuned presets (1..64 and 1, 8, 32 seeds in
# one program), then the per-phase profile of the study presets at 5 seeds (the study's four
# reasons for SAC's cost; training against the physics at the same batch). Solver capped at 4x8,
# as in every GPU training run. Each script writes its JSON as it goes, so a deadline keeps
# what was timed.
#   DEADLINE=580 bash benchmarks/gpu/call_j.sh
. benchmarks/gpu/setup.sh
CAP="env.solver_iterations=4 env.ls_iterations=8"
timeout $(upto 260) python3 benchmarks/seeds.py --presets ppo_study_x32,sac_study \
  --seeds 1,2,4,8,16,32,64 --iterations 1 --compile-workers 14 --overrides "$CAP" \
  --out $OUT/seeds_study.json
[ $(left) -gt 120 ] && timeout $(upto 170) python3 benchmarks/seeds.py \
  --presets ppo_tuned,sac_tuned --seeds 1,8,32 --iterations 1 --compile-workers 6 \
  --overrides "$CAP" --out $OUT/seeds_tuned.json
[ $(left) -gt 90 ] && timeout $(($(left) - 10)) python3 benchmarks/profile.py \
  --presets sac_study,ppo_study_x32 --seeds 5 --compile-workers 14 --overrides "$CAP" \
  --out $OUT/profile_study.json
python3 benchmarks/tables.py $OUT/*.json
