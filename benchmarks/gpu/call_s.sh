# GPU call S (issue 8): the study's base PPO on both environments (benchmarks/runs_gpu_s_ppo.txt,
# both at once, at most 300 s), then the study SAC Hopper at 64 x 64 alone to 1M steps
# (benchmarks/runs_gpu_s_sac.txt) in the time left. More than one call's work: run it again on the
# same warm machine; grid.py keeps finished runs and resumes the others from their checkpoints.
#   DEADLINE=580 bash benchmarks/gpu/call_s.sh     (then DEADLINE=500 for the next calls)
. benchmarks/gpu/setup.sh
export JAX_COMPILATION_CACHE_DIR=/tmp/jax_cache  # as call_h.sh: resumed runs load their programs
phase() {  # $1 runs file, $2 the most seconds its runs may take
  local base=$(basename $1 .txt) work=/tmp/grid_$(basename $1 .txt)
  # 130 s between the runs' budget and the deadline: a run finishes its chunk and checkpoint
  # after SIGTERM (up to 90 s), then the archive
  python3 benchmarks/grid.py --concurrent --runs $1 --work $work \
    --max-budget $(upto $2) --out $OUT/grid_${base#runs_gpu_}.json
  tail -n 3 $work/*.log
  tar czf $OUT/runs_${base#runs_gpu_}.tgz -C $work --exclude=checkpoint --exclude=tb .
}
phase benchmarks/runs_gpu_s_ppo.txt 300
[ $(left) -gt 250 ] && phase benchmarks/runs_gpu_s_sac.txt $(($(left) - 130))
python3 benchmarks/tables.py $OUT/*.json
