# GPU call H: four tuned SAC variants at once (grid.py --concurrent, 2 seeds x 1M steps each), to
# choose the tuned SAC presets. More compute than one call: run it again on the same warm machine
# and grid.py keeps the finished runs and resumes the others from their checkpoints.
#   DEADLINE=580 bash benchmarks/gpu/call_h.sh
# RUNS=FILE runs another runs file the same way; call I is the study's SAC preset at 64
# environments per seed: RUNS=benchmarks/runs_gpu_i.txt DEADLINE=580 bash benchmarks/gpu/call_h.sh
. benchmarks/gpu/setup.sh
# JAX's persistent compilation cache on the warm machine's disk: a call that resumes the grid
# loads each run's compiled program instead of compiling it again (on this CPU a one-seed PPO
# run's compile fell from 116 s to 32 s on its second start)
export JAX_COMPILATION_CACHE_DIR=/tmp/jax_cache
RUNS=${RUNS:-benchmarks/runs_gpu_h.txt}
BASE=$(basename $RUNS .txt)  # runs_gpu_h
WORK=/tmp/grid_$BASE
NAME=${BASE#runs_gpu_}
# each run's budget leaves room for grid.py's 90 s grace after SIGTERM (the chunk in flight and
# the checkpoint) and the archive below: at 60 s of margin session 13's first study-grid call ran
# into the device's 10-minute limit and was killed before it wrote its record
python3 benchmarks/grid.py --concurrent --runs $RUNS --work $WORK \
  --max-budget $(($(left) - 130)) --out $OUT/grid_$NAME.json
tail -n 3 $WORK/*.log
tar czf $OUT/runs_$NAME.tgz -C $WORK --exclude=checkpoint --exclude=tb .
python3 benchmarks/tables.py $OUT/*.json
