# GPU call A: the physics sweep (both envs, both models, batch 1 to 32768); the 1-GPU point of
# the scaling curve; batch-1 latency under two solver settings, with and without CUDA-graph while
# loops (XLA command buffers).   bash benchmarks/gpu/call_a.sh   (OUT: the folder that comes back)
. benchmarks/gpu/setup.sh
timeout $(upto 250) python3 benchmarks/physics.py --group-by env --compile-workers 8 --steps 50 \
  --out $OUT/physics.json
. benchmarks/gpu/steps_a.sh
scaling_point
latency_cap
latency_cmdbuf $(left)
python3 benchmarks/tables.py $OUT/*.json
