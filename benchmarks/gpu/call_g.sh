# GPU call G: tuned PPO HalfCheetah variants at once (grid.py --concurrent, 14.9M steps per seed,
# benchmarks/runs_gpu_g.txt; all start at std 0.135 after session 15's CPU probe), to choose the
# tuned preset; then, as a second call on the same warm machine, the chosen one alone for the
# 5-minute target: RUNS=benchmarks/runs_gpu_g_solo.txt. call_h.sh runs both (its compilation
# cache, and 130 s between the runs' budget and the deadline); a call cut short resumes.
#   DEADLINE=560 bash benchmarks/gpu/call_g.sh
#   RUNS=benchmarks/runs_gpu_g_solo.txt DEADLINE=560 bash benchmarks/gpu/call_g.sh
RUNS=${RUNS:-benchmarks/runs_gpu_g.txt} exec bash benchmarks/gpu/call_h.sh
