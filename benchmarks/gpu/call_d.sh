# GPU call D: four results runs at once on one GPU (grid.py --concurrent; each run's wall-clock is
# contended and its record says so): study PPO on both environments with parallel collection,
# and tuned SAC on both for 1M steps.   DEADLINE=590 bash benchmarks/gpu/call_d.sh
# RUNS=FILE runs another runs file the same way (e.g. only the SAC lines of runs_gpu_d.txt).
. benchmarks/gpu/setup.sh
# each run's budget ends 110 s before the deadline: time to finish its chunk and pack the results
python3 benchmarks/grid.py --concurrent --runs ${RUNS:-benchmarks/runs_gpu_d.txt} --work /tmp/grid \
  --max-budget $(($(left) - 110)) --out $OUT/grid_d.json
tail -n 3 /tmp/grid/*.log
tar czf $OUT/runs_d.tgz -C /tmp/grid --exclude=checkpoint .
python3 benchmarks/tables.py $OUT/*.json
