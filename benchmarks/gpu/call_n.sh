# GPU call N (issue 9): the tuned presets' phase profiles (training against the physics at 2,048
# and 128 envs per seed), the tuned SAC seed sweep, and XLA command buffers (CUDA graphs for
# while loops and conditionals) against none on the study SAC preset, one process each.
#   DEADLINE=575 bash benchmarks/gpu/call_n.sh
. benchmarks/gpu/setup.sh
CAP="env.solver_iterations=4 env.ls_iterations=8"
CMDBUF="--xla_gpu_enable_command_buffer=+WHILE,+CONDITIONAL --xla_gpu_graph_min_graph_size=1"
timeout $(upto 200) python3 benchmarks/profile.py --presets ppo_tuned,sac_tuned --seeds 5 \
  --compile-workers 14 --overrides "$CAP" --out $OUT/profile_tuned.json
[ $(left) -gt 150 ] && timeout $(upto 170) python3 benchmarks/seeds.py --presets sac_tuned \
  --seeds 1,8,32 --iterations 1 --compile-workers 3 --overrides "$CAP" --out $OUT/seeds_sac_tuned.json
[ $(left) -gt 100 ] && timeout $(upto 90) python3 benchmarks/seeds.py --presets sac_study --seeds 5 \
  --iterations 1 --overrides "$CAP" --out $OUT/seeds_sac_study_plain.json
[ $(left) -gt 80 ] && XLA_FLAGS="$CMDBUF" timeout $(($(left) - 10)) python3 benchmarks/seeds.py \
  --presets sac_study --seeds 5 --iterations 1 --overrides "$CAP" --out $OUT/seeds_sac_study_cmdbuf.json
python3 benchmarks/tables.py $OUT/*.json
