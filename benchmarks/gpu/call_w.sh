# GPU call W (issue 8): the study's base PPO on Hopper, 5 seeds x 1M steps at 64 envs x 32 steps,
# alone (benchmarks/runs_gpu_w.txt). Call U's shared run compiled in 170 s and ran 6,859 steps/s.
# Alone on an H100 (session 61, grid_w_h100.json) it compiled in 130 s and ran 13,686 steps/s,
# 0.75 s per iteration: the 488 iterations need about 365 s of training, so two calls on one warm
# machine (grid.py resumes from the checkpoint the first one leaves there).
#   DEADLINE=580 bash benchmarks/gpu/call_w.sh     (then again at once, DEADLINE=300 or so)
# Done in session 62 (grid_w_1m_h100.json): 472 of 488 iterations in the first call, the rest in
# a second at DEADLINE 260; 344 s of training, 117 s of compiling.
. benchmarks/gpu/setup.sh
grid_phase benchmarks/runs_gpu_w.txt
python3 benchmarks/tables.py $OUT/*.json
