# GPU call G: four variants of tuned PPO HalfCheetah at once (grid.py --concurrent, 2 seeds each,
# 14.9M steps per seed), to choose the one to put in runs_gpu_c_cap.txt, which call E runs alone
# against the 5-minute target.
#   DEADLINE=560 bash benchmarks/gpu/call_g.sh
. benchmarks/gpu/setup.sh
python3 benchmarks/grid.py --concurrent --runs benchmarks/runs_gpu_g.txt --work /tmp/grid_g \
  --max-budget $(($(left) - 40)) --out $OUT/grid_g.json
tail -n 3 /tmp/grid_g/*.log
tar czf $OUT/runs_g.tgz -C /tmp/grid_g --exclude=checkpoint --exclude=tb .
python3 benchmarks/tables.py $OUT/*.json
