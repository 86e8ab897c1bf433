# GPU call A: the physics sweep (both envs, both models, batch 1 to 32768); the 1-GPU point of
# the scaling curve; batch-1 latency under two solver settings, with and without CUDA-graph while
# loops (XLA command buffers).   bash benchmarks/gpu/call_a.sh   (OUT: the folder that comes back)
. benchmarks/gpu/setup.sh
timeout $(upto 250) python3 benchmarks/physics.py --group-by env --compile-workers 8 --steps 50 \
  --out $OUT/physics.json
[ $(left) -gt 40 ] && timeout $(upto 130) python3 benchmarks/scaling.py --preset ppo_tuned \
  --devices 1 --per-device 4 --total 8 --out $OUT/scaling.json
LAT="--envs hopper,halfcheetah --models gymnasium --group-by all --compile-workers 8 --steps 50"
CMDBUF="--xla_gpu_enable_command_buffer=+WHILE,+CONDITIONAL --xla_gpu_graph_min_graph_size=1"
[ $(left) -gt 60 ] && timeout $(upto 80) python3 benchmarks/physics.py $LAT --batches 1,1024 \
  --solvers 4x8 --out $OUT/latency_4x8.json
[ $(left) -gt 60 ] && XLA_FLAGS="$CMDBUF" timeout $(left) python3 benchmarks/physics.py $LAT \
  --batches 1 --solvers default,4x8 --out $OUT/latency_cmdbuf.json
python3 benchmarks/tables.py $OUT/*.json
