# GPU call S (issues 4 and 8): the study SAC on both environments at 64 x 64 to 1M steps
# (benchmarks/runs_gpu_s_sac.txt, both at once). More than one call's work: run it again on the
# same warm machine; grid.py keeps finished runs and resumes the others from their checkpoints.
# The study's base PPO (benchmarks/runs_gpu_s_ppo.txt) is no longer a phase here: call U finished
# its HalfCheetah run and call W (benchmarks/gpu/call_w.sh) runs its Hopper one alone.
#   DEADLINE=580 bash benchmarks/gpu/call_s.sh     (then DEADLINE=500 for the next calls)
. benchmarks/gpu/setup.sh
grid_phase benchmarks/runs_gpu_s_sac.txt
python3 benchmarks/tables.py $OUT/*.json
