# The three runs here, one after another on the 2-core CPU (JAX 0.10.2); x16 ran at nice 19
# beside a CI run, so its compile time (843 s) is not a cost figure.
cd /work/main
for cfg in "x256:256:8" "x64:64:32" "x16:16:128"; do
  IFS=: read name envs steps <<< "$cfg"
  nice -n 5 python -m rlbench.run experiment=paper_ppo_hopper seeds=2 total_steps=98304 \
    algo.num_envs=$envs algo.rollout_steps=$steps algo.eval_every=16 \
    env.solver_iterations=4 env.ls_iterations=8 hydra.run.dir=/tmp/hopx/$name > /tmp/hopx/$name.log 2>&1
done
# then 16 x 128 for 3 seeds x 249,856 steps (122 iterations), also at nice 19 beside a CI run
nice -n 19 python -m rlbench.run experiment=paper_ppo_hopper seeds=3 total_steps=249856 \
  algo.num_envs=16 algo.rollout_steps=128 algo.eval_every=61 env.solver_iterations=4 \
  env.ls_iterations=8 hydra.run.dir=/tmp/hopx/x16_250k > /tmp/hopx/x16_250k.log 2>&1
