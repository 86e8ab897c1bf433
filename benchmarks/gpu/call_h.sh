# GPU call H: four tuned SAC variants at once (grid.py --concurrent, 2 seeds x 1M steps each), to
# choose the tuned SAC presets. More compute than one call: run it again on the same warm machine
# and grid.py keeps the finished runs and resumes the others from their checkpoints.
#   DEADLINE=580 bash benchmarks/gpu/call_h.sh
# RUNS=FILE runs another runs file the same way; call I is the study's SAC preset at 64
# environments per seed: RUNS=benchmarks/runs_gpu_i.txt DEADLINE=580 bash benchmarks/gpu/call_h.sh
. benchmarks/gpu/setup.sh
grid_phase "${RUNS:-benchmarks/runs_gpu_h.txt}"
python3 benchmarks/tables.py $OUT/*.json
