# GPU call T (issue 9, a short session's one call): XLA command buffers (CUDA graphs for while
# loops and conditionals) against none on the raw physics at one environment, the per-step latency
# floor under every one-environment study preset, one process per flag setting (XLA reads its
# flags once) and each process timed alone. HalfCheetah first, then Hopper, so that a call cut
# short still brings back a pair.
#   DEADLINE=200 bash benchmarks/gpu/call_t.sh
. benchmarks/gpu/setup.sh
CMDBUF="--xla_gpu_enable_command_buffer=+WHILE,+CONDITIONAL --xla_gpu_graph_min_graph_size=1"
for env in halfcheetah hopper; do
  timeout $(upto 100) python3 benchmarks/physics.py --envs $env --models gymnasium --batches 1 \
    --steps 200 --repeats 3 --solvers 4x8 --out $OUT/latency_${env}_plain.json
  XLA_FLAGS="$CMDBUF" timeout $(upto 100) python3 benchmarks/physics.py --envs $env \
    --models gymnasium --batches 1 --steps 200 --repeats 3 --solvers 4x8 \
    --out $OUT/latency_${env}_cmdbuf.json
done
python3 benchmarks/tables.py $OUT/*.json
