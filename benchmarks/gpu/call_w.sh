# GPU call W (issue 8): the study's base PPO on Hopper, 5 seeds x 1M steps at 64 envs x 32 steps,
# alone (benchmarks/runs_gpu_w.txt). Call U's shared run compiled in 170 s and ran 6,859 steps/s.
#   DEADLINE=580 bash benchmarks/gpu/call_w.sh
. benchmarks/gpu/setup.sh
grid_phase benchmarks/runs_gpu_w.txt
python3 benchmarks/tables.py $OUT/*.json
