# GPU call O (issue 9, what call N left): XLA command buffers (CUDA graphs for while loops and
# conditionals) against none, on the study SAC preset at one environment per seed (physics
# latency-bound) and at 64 environments x 64 updates per vectorised step (the study grid's form,
# update-bound; its rate alone on the GPU, which the grid only measured shared), both flag
# settings in this call so that the ratio is taken on one machine (one process each: XLA reads
# its flags once); then the tuned SAC seed sweep if time is left.
#   DEADLINE=575 bash benchmarks/gpu/call_o.sh
. benchmarks/gpu/setup.sh
CAP="env.solver_iterations=4 env.ls_iterations=8"
CMDBUF="--xla_gpu_enable_command_buffer=+WHILE,+CONDITIONAL --xla_gpu_graph_min_graph_size=1"
timeout $(upto 170) python3 benchmarks/seeds.py --presets sac_study,sac_study_x64 --seeds 5 \
  --iterations 2 --repeats 5 --compile-workers 2 --overrides "$CAP" \
  --out $OUT/seeds_sac_study_plain.json
XLA_FLAGS="$CMDBUF" timeout $(upto 170) python3 benchmarks/seeds.py \
  --presets sac_study,sac_study_x64 --seeds 5 --iterations 2 --repeats 5 --compile-workers 2 \
  --overrides "$CAP" --out $OUT/seeds_sac_study_cmdbuf.json
[ $(left) -gt 100 ] && timeout $(($(left) - 10)) python3 benchmarks/seeds.py --presets sac_tuned \
  --seeds 1,8 --iterations 1 --compile-workers 2 --overrides "$CAP" --out $OUT/seeds_sac_tuned.json
python3 benchmarks/tables.py $OUT/*.json
