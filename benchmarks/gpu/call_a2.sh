# GPU call A2: call A without what session 3 measured (Hopper's Gymnasium model, Brax's Hopper
# up to 1024), in the order that completes issues soonest: HalfCheetah's physics sweep on both
# models and Brax's Hopper at 32768 (the rest of the physics ceiling); the 1-GPU point of the
# scaling curve; then batch-1 latency under a solver cap and with CUDA-graph while loops (XLA
# command buffers).
#   DEADLINE=480 bash benchmarks/gpu/call_a2.sh   (OUT: the folder that comes back)
. benchmarks/gpu/setup.sh
timeout $(upto 210) python3 benchmarks/physics.py --envs halfcheetah --group-by env \
  --compile-workers 8 --steps 50 --out $OUT/physics_halfcheetah.json
[ $(left) -gt 70 ] && timeout $(upto 100) python3 benchmarks/physics.py --envs hopper \
  --models brax --batches 32768 --steps 50 --out $OUT/physics_hopper_brax_32768.json
. benchmarks/gpu/steps_a.sh
scaling_point
latency_cap
latency_cmdbuf $(upto 90)
python3 benchmarks/tables.py $OUT/*.json
