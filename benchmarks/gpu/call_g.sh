# GPU call G: two tuned PPO HalfCheetah variants at once (grid.py --concurrent, 2 seeds x 14.9M
# steps each, benchmarks/runs_gpu_g.txt: reward normalisation, Brax's larger batch; both from std
# 0.135), for when std 0.135 alone (call_u.sh, benchmarks/runs_gpu_g_solo.txt) falls short of the
# public best. call_h.sh runs it (its compilation cache, and 130 s between the runs' budget and
# the deadline); a call cut short resumes on the same warm machine.
#   DEADLINE=560 bash benchmarks/gpu/call_g.sh
# The chosen one then runs alone for the 5-minute target: edit runs_gpu_g_solo.txt to it and
#   RUNS=benchmarks/runs_gpu_g_solo.txt DEADLINE=560 bash benchmarks/gpu/call_g.sh
RUNS=${RUNS:-benchmarks/runs_gpu_g.txt} exec bash benchmarks/gpu/call_h.sh
