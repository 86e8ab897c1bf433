# GPU call A: tuned PPO on HalfCheetah against the 5-minute target, then the physics sweep.
# bash benchmarks/gpu/call_a.sh   (OUT is the folder that comes back)
. benchmarks/gpu/setup.sh
python3 benchmarks/grid.py --runs benchmarks/runs_gpu_c.txt --work /tmp/grid --out $OUT/grid_c.json
tail -3 /tmp/grid/*.log
tar czf $OUT/runs_c.tgz -C /tmp/grid --exclude=checkpoint .
timeout $((585 - SECONDS)) python3 benchmarks/physics.py --group-by env --compile-workers 8 \
  --steps 50 --out $OUT/physics.json
python3 benchmarks/tables.py $OUT/*.json
