# GPU call N (issue 9): the phase profiles of the study PPO and the tuned presets (training
# against the physics at 32, 2,048 and 128 envs per seed), then XLA command buffers (CUDA graphs
# for while loops and conditionals) against none on the study SAC preset, one process each,
# then the tuned SAC seed sweep if time is left.
#   DEADLINE=575 bash benchmarks/gpu/call_n.sh
. benchmarks/gpu/setup.sh
CAP="env.solver_iterations=4 env.ls_iterations=8"
CMDBUF="--xla_gpu_enable_command_buffer=+WHILE,+CONDITIONAL --xla_gpu_graph_min_graph_size=1"
timeout $(upto 290) python3 benchmarks/profile.py --presets ppo_study_x32,ppo_tuned,sac_tuned \
  --seeds 5 --compile-workers 14 --overrides "$CAP" --out $OUT/profile_ppo_tuned.json
[ $(left) -gt 100 ] && timeout $(upto 110) python3 benchmarks/seeds.py --presets sac_study --seeds 5 \
  --iterations 1 --overrides "$CAP" --out $OUT/seeds_sac_study_plain.json
[ $(left) -gt 80 ] && XLA_FLAGS="$CMDBUF" timeout $(upto 110) python3 benchmarks/seeds.py \
  --presets sac_study --seeds 5 --iterations 1 --overrides "$CAP" --out $OUT/seeds_sac_study_cmdbuf.json
[ $(left) -gt 100 ] && timeout $(($(left) - 10)) python3 benchmarks/seeds.py --presets sac_tuned \
  --seeds 1,8,32 --iterations 1 --compile-workers 3 --overrides "$CAP" --out $OUT/seeds_sac_tuned.json
python3 benchmarks/tables.py $OUT/*.json
