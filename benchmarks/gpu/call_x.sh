# GPU call X (issue 9): the seed counts issue 9's sweep (1, 2, 4, 8, 16, 32, 64) still lacks on a
# GPU: the tuned SAC (64 x 64, `sac_study_x64`) at 64 seeds, then the study SAC (`sac_study`) and
# the tuned PPO (`ppo_tuned`) at 2, 4, 16 and 64. Each phase times one seed again, so that every
# ratio to one seed is taken in one process (iterations as in the files they complete: call V's
# default for sac_study_x64, one for the others, as seeds_sac_study_h200.json and
# seeds_ppo_tuned_h200.json). seeds.py writes its JSON after every row, so a deadline keeps the
# rows already timed.
#   DEADLINE=580 bash benchmarks/gpu/call_x.sh
# Done in session 62 on an H100: at DEADLINE 580 the second phase timed sac_study and reached the
# deadline before ppo_tuned, which a second command timed alone (seeds_*_h100.json).
. benchmarks/gpu/setup.sh
CAP="env.solver_iterations=4 env.ls_iterations=8"
timeout $(upto 250) python3 benchmarks/seeds.py --presets sac_study_x64 --seeds 1,64 \
  --compile-workers 2 --overrides "$CAP" --out $OUT/seeds_sac_study_x64_64.json
[ $(left) -gt 150 ] && timeout $(($(left) - 10)) python3 benchmarks/seeds.py \
  --presets sac_study,ppo_tuned --seeds 1,2,4,16,64 --iterations 1 --compile-workers 10 \
  --overrides "$CAP" --out $OUT/seeds_rest.json
python3 benchmarks/tables.py $OUT/*.json
