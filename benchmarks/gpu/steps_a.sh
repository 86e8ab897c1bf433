# The steps GPU calls A and A2 share (sourced after setup.sh): the 1-GPU point of the scaling
# curve, and batch-1 latency under a solver cap, then with CUDA-graph while loops (XLA command
# buffers). `latency_cmdbuf LIMIT` is the last step's time limit in seconds.
LAT="--envs hopper,halfcheetah --models gymnasium --group-by all --compile-workers 8 --steps 50"
CMDBUF="--xla_gpu_enable_command_buffer=+WHILE,+CONDITIONAL --xla_gpu_graph_min_graph_size=1"
scaling_point() {
  [ $(left) -gt 40 ] && timeout $(upto 130) python3 benchmarks/scaling.py --preset ppo_tuned \
    --devices 1 --per-device 4 --total 8 --out $OUT/scaling.json
}
latency_cap() {
  [ $(left) -gt 60 ] && timeout $(upto 80) python3 benchmarks/physics.py $LAT --batches 1,1024 \
    --solvers 4x8 --out $OUT/latency_4x8.json
}
latency_cmdbuf() {
  [ $(left) -gt 60 ] && XLA_FLAGS="$CMDBUF" timeout $1 python3 benchmarks/physics.py $LAT \
    --batches 1 --solvers default,4x8 --out $OUT/latency_cmdbuf.json
}
