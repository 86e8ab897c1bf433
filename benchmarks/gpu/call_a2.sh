# GPU call A2: call A without what session 3 measured (Hopper's Gymnasium model, Brax's Hopper
# up to 1024), most valuable first: HalfCheetah's physics sweep on both models; the 1-GPU point of
# the scaling curve; batch-1 latency under a solver cap, then with CUDA-graph while loops (XLA
# command buffers); Brax's Hopper at 32768 last.
#   DEADLINE=480 bash benchmarks/gpu/call_a2.sh   (OUT: the folder that comes back)
. benchmarks/gpu/setup.sh
timeout $(upto 210) python3 benchmarks/physics.py --envs halfcheetah --group-by env \
  --compile-workers 8 --steps 50 --out $OUT/physics_halfcheetah.json
[ $(left) -gt 40 ] && timeout $(upto 130) python3 benchmarks/scaling.py --preset ppo_tuned \
  --devices 1 --per-device 4 --total 8 --out $OUT/scaling.json
LAT="--envs hopper,halfcheetah --models gymnasium --group-by all --compile-workers 8 --steps 50"
CMDBUF="--xla_gpu_enable_command_buffer=+WHILE,+CONDITIONAL --xla_gpu_graph_min_graph_size=1"
[ $(left) -gt 60 ] && timeout $(upto 80) python3 benchmarks/physics.py $LAT --batches 1,1024 \
  --solvers 4x8 --out $OUT/latency_4x8.json
[ $(left) -gt 60 ] && XLA_FLAGS="$CMDBUF" timeout $(upto 90) python3 benchmarks/physics.py $LAT \
  --batches 1 --solvers default,4x8 --out $OUT/latency_cmdbuf.json
[ $(left) -gt 70 ] && timeout $(left) python3 benchmarks/physics.py --envs hopper --models brax \
  --batches 32768 --steps 50 --out $OUT/physics_hopper_brax_32768.json
python3 benchmarks/tables.py $OUT/*.json
