# GPU call U (issues 3 and 8), for a session with 30 minutes of device time: the tuned PPO
# HalfCheetah at std 0.135 alone on the card, 5 seeds x 14.9M steps
# (benchmarks/runs_gpu_g_solo.txt: its returns choose the preset, and alone its wall-clock is the
# 5-minute target's; session 7's std-1.0 run of the same program took 77 s to compile and 177 s
# to run on an H100), then the study's base PPO on both environments at once
# (benchmarks/runs_gpu_s_ppo.txt, call S's first phase) if 280 s are left (its compile and run,
# and the 130 s margin). Run again on the same warm machine to resume what a deadline stopped.
#   DEADLINE=585 bash benchmarks/gpu/call_u.sh
. benchmarks/gpu/setup.sh
grid_phase benchmarks/runs_gpu_g_solo.txt 330
[ $(left) -gt 280 ] && grid_phase benchmarks/runs_gpu_s_ppo.txt
python3 benchmarks/tables.py $OUT/*.json
