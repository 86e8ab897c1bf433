# GPU call Y (issue 8), for a session with less device time than call S needs (about 1,200 s for
# the study SAC Hopper to reach 1M): on an H100, the tuned PPO HalfCheetah at std 0.135 alone on
# the card (benchmarks/runs_gpu_g_solo.txt, call U's first phase: 283 s for the whole process on
# an H200), whose wall-clock is the 5-minute target issue 8 names for one H100; then, where 300 s
# are left (on an H200 at once), the study's base PPO Hopper to 1M (call W's runs_gpu_w.txt: call
# U's shared run compiled in 170 s and ran 6,859 steps/s, so about 320 s alone; with less, what it
# ran is kept and a later call resumes it).
#   DEADLINE=580 bash benchmarks/gpu/call_y.sh      (then call_w.sh on the same machine if skipped)
. benchmarks/gpu/setup.sh
if nvidia-smi --query-gpu=name --format=csv,noheader | grep -q H100; then
  grid_phase benchmarks/runs_gpu_g_solo.txt 330
fi
[ $(left) -gt 300 ] && grid_phase benchmarks/runs_gpu_w.txt
python3 benchmarks/tables.py $OUT/*.json
