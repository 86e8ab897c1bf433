# The three runs here, one after another on the 2-core CPU (JAX 0.10.2); x16 ran at nice 19
# beside a CI run, so its compile time (843 s) is not a cost figure.
cd /work/main
for cfg in "x256:256:8" "x64:64:32" "x16:16:128"; do
  IFS=: read name envs steps <<< "$cfg"
  nice -n 5 python -m rlbench.run experiment=paper_ppo_hopper seeds=2 total_steps=98304 \
    algo.num_envs=$envs algo.rollout_steps=$steps algo.eval_every=16 \
    env.solver_iterations=4 env.ls_iterations=8 hydra.run.dir=/tmp/hopx/$name > /tmp/hopx/$name.log 2>&1
done
