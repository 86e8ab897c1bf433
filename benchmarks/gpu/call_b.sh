# GPU call B: the 1-GPU point of the scaling curve; batch-1 latency under two solver settings,
# with and without CUDA-graph while loops (XLA command buffers); the study presets at 1, 5 and 32
# seeds in one program, and at 5 seeds under the command-buffer flags.
. benchmarks/gpu/setup.sh
timeout 150 python3 benchmarks/scaling.py --preset ppo_tuned --devices 1 --per-device 4 \
  --total 8 --out $OUT/scaling.json
CMDBUF="--xla_gpu_enable_command_buffer=FUSION,CUBLAS,CUSTOM_CALL,CONDITIONAL,WHILE --xla_gpu_graph_min_graph_size=1"
LAT="--envs hopper,halfcheetah --models gymnasium --batches 1 --solvers default,4x8 --group-by all --compile-workers 8 --steps 50"
timeout 90 python3 benchmarks/physics.py $LAT --out $OUT/latency_default.json
XLA_FLAGS="$CMDBUF" timeout 90 python3 benchmarks/physics.py $LAT --out $OUT/latency_cmdbuf.json
timeout 130 python3 benchmarks/seeds.py --presets ppo_study_x32,sac_study --seeds 1,5,32 \
  --compile-workers 8 --out $OUT/seeds_study.json
XLA_FLAGS="$CMDBUF" timeout $((585 - SECONDS)) python3 benchmarks/seeds.py \
  --presets ppo_study_x32,sac_study --seeds 5 --out $OUT/seeds_study_cmdbuf.json
python3 benchmarks/tables.py $OUT/*.json
