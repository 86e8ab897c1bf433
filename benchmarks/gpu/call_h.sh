# GPU call H: four tuned SAC variants at once (grid.py --concurrent, 2 seeds x 1M steps each), to
# choose the tuned SAC presets. More compute than one call: run it again on the same warm machine
# and grid.py keeps the finished runs and resumes the others from their checkpoints.
#   DEADLINE=580 bash benchmarks/gpu/call_h.sh
. benchmarks/gpu/setup.sh
python3 benchmarks/grid.py --concurrent --runs benchmarks/runs_gpu_h.txt --work /tmp/grid_h \
  --max-budget $(($(left) - 60)) --out $OUT/grid_h.json
tail -n 3 /tmp/grid_h/*.log
tar czf $OUT/runs_h.tgz -C /tmp/grid_h --exclude=checkpoint --exclude=tb .
python3 benchmarks/tables.py $OUT/*.json
