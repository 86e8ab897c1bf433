# GPU call F (short, for what is left of a session's device time): 1 seed against 32 in one
# program for the study and tuned presets of both algorithms (HalfCheetah, default solver).
# seeds.py writes its JSON after each preset, so a deadline keeps the presets already timed.
#   DEADLINE=250 bash benchmarks/gpu/call_f.sh
. benchmarks/gpu/setup.sh
timeout $(($(left) - 15)) python3 benchmarks/seeds.py \
  --presets ppo_study_x32,sac_study,ppo_tuned,sac_tuned --seeds 1,32 --compile-workers 8 \
  --out $OUT/seeds_1_32.json
python3 benchmarks/tables.py $OUT/*.json
