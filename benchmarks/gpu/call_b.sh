# GPU call B: the 1-GPU point of the scaling curve, batch-1 latency under solver settings and
# CUDA-graph while loops, and 1 seed against 32 for the four presets.
. benchmarks/gpu/setup.sh
timeout 150 python3 benchmarks/scaling.py --preset ppo_tuned --devices 1 --per-device 4 \
  --total 8 --out $OUT/scaling.json
LAT="--envs hopper,halfcheetah --models gymnasium --batches 1 --solvers default,4x8 --group-by all --compile-workers 8 --steps 50"
timeout 100 python3 benchmarks/physics.py $LAT --out $OUT/latency_default.json
XLA_FLAGS="--xla_gpu_enable_command_buffer=FUSION,CUBLAS,CUSTOM_CALL,CONDITIONAL,WHILE --xla_gpu_graph_min_graph_size=1" \
  timeout 100 python3 benchmarks/physics.py $LAT --out $OUT/latency_cmdbuf.json
timeout $((585 - SECONDS)) python3 benchmarks/seeds.py --presets ppo_tuned,sac_tuned,ppo_study_x32,sac_study \
  --seeds 1,32 --compile-workers 8 --out $OUT/seeds.json
python3 benchmarks/tables.py $OUT/*.json
