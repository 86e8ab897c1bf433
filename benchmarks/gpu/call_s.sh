# GPU call S (issue 8): the study's base PPO on both environments (benchmarks/runs_gpu_s_ppo.txt,
# both at once, at most 300 s), then the study SAC Hopper at 64 x 64 alone to 1M steps
# (benchmarks/runs_gpu_s_sac.txt) in the time left. More than one call's work: run it again on the
# same warm machine; grid.py keeps finished runs and resumes the others from their checkpoints.
#   DEADLINE=580 bash benchmarks/gpu/call_s.sh     (then DEADLINE=500 for the next calls)
. benchmarks/gpu/setup.sh
grid_phase benchmarks/runs_gpu_s_ppo.txt 300
[ $(left) -gt 250 ] && grid_phase benchmarks/runs_gpu_s_sac.txt
python3 benchmarks/tables.py $OUT/*.json
