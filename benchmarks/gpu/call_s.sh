# GPU call S (issues 4 and 8): the study SAC on Hopper at 64 x 64, 5 seeds to 1M steps, alone
# (benchmarks/runs_gpu_s_hopper.txt). More than one call's work: run it again on the same warm
# machine; grid.py keeps a finished run and resumes an unfinished one from its checkpoint.
# Session 43 ran this call on runs_gpu_s_sac.txt (the study SAC on both environments at once):
# HalfCheetah finished its 1M steps (benchmarks/results/grid_s_sac_h200.json), Hopper stopped at
# 537,600. The study's base PPO Hopper is call W (benchmarks/gpu/call_w.sh), after this one.
# Session 61 ran it to 1M on an H100 (benchmarks/results/grid_s_hopper_h100.json): done.
#   DEADLINE=580 bash benchmarks/gpu/call_s.sh     (then DEADLINE=560 or what is left for the next)
. benchmarks/gpu/setup.sh
grid_phase benchmarks/runs_gpu_s_hopper.txt
python3 benchmarks/tables.py $OUT/*.json
