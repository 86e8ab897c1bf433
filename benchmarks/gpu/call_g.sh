# GPU call G: four variants of tuned PPO HalfCheetah at once (grid.py --concurrent, 2 seeds each,
# 14.9M steps per seed, benchmarks/runs_gpu_g.txt), to choose the tuned preset. call_h.sh runs it
# (its compilation cache, and 130 s between the runs' budget and the deadline).
#   DEADLINE=560 bash benchmarks/gpu/call_g.sh
RUNS=benchmarks/runs_gpu_g.txt exec bash benchmarks/gpu/call_h.sh
