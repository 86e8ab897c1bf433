"""Bad input fails before anything compiles, with a message naming the field and what is allowed."""

import os

import pytest
from hydra import compose, initialize_config_dir
from hydra.errors import HydraException
from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException

from rlbench.config import ConfigError
from rlbench.run import CONFIG_DIR, build_configs


def configs(overrides):
    with initialize_config_dir(config_dir=CONFIG_DIR, version_base=None):
        cfg = compose(config_name="config", overrides=overrides)
    d = OmegaConf.to_container(cfg, resolve=True)
    d.pop("resume"), d.pop("matmul_precision")
    return build_configs(d)


@pytest.mark.parametrize(
    "algo,env",
    [(a, e) for a in ("ppo", "ppo_base", "sac") for e in ("hopper", "halfcheetah")],
)
def test_every_paper_preset_builds_with_the_study_values(algo, env):
    run, cfg = configs([f"experiment=paper_{algo}_{env}"])
    assert run.algo == algo and run.env.name == env and run.seeds == 5
    assert cfg.total_steps == 1_000_000 and cfg.learning_rate == 3e-4 and cfg.gamma == 0.99
    if algo == "sac":
        assert (cfg.tau, cfg.batch_size, cfg.buffer_size) == (0.005, 256, 1_000_000)
    else:
        assert (cfg.clip_eps, cfg.init_std, cfg.learn_std) == (0.2, 0.5, False)
        assert cfg.actor_hidden == (64, 64) and cfg.activation == "relu"
        assert cfg.rollout_steps == 2048 and cfg.num_envs == 1
    if algo == "ppo":
        assert (cfg.gae_lambda, cfg.num_epochs, cfg.vf_coef, cfg.ent_coef) == (0.95, 10, 0.5, 0.01)
        assert cfg.minibatch_size == 2048 // 32


# the presets that cap the constraint solver, as every GPU run of them did
SOLVER_CAPPED = [
    "tuned_ppo_hopper",
    "tuned_ppo_halfcheetah",
    "tuned_sac_hopper",
    "tuned_sac_halfcheetah",
    "brax_sac_hopper",
    "brax_sac_halfcheetah",
]


def gpu_runs(runs_file):
    """``(label, budget, overrides)`` rows of a ``benchmarks/`` runs file, as grid.py reads them."""
    from benchmarks.grid import read_runs

    return read_runs(os.path.join(os.path.dirname(__file__), "..", "benchmarks", runs_file))


@pytest.mark.parametrize("name", ["quick", *SOLVER_CAPPED, "zoo_ppo_halfcheetah"])
def test_other_presets_build(name):
    algo = "sac" if "sac" in name else "ppo"
    configs([f"algo={algo}", f"experiment={name}"])


@pytest.mark.parametrize("name", SOLVER_CAPPED)
def test_tuned_presets_cap_the_solver_as_their_gpu_runs_did(name):
    run, _ = configs([f"experiment={name}"])
    assert (run.env.solver_iterations, run.env.ls_iterations) == (4, 8)
    run, _ = configs([f"experiment={name}", "env.solver_iterations=0", "env.ls_iterations=0"])
    assert (run.env.solver_iterations, run.env.ls_iterations) == (0, 0)  # the model file's


def test_paper_presets_keep_the_model_files_solver():
    run, _ = configs(["experiment=paper_sac_hopper"])
    assert (run.env.solver_iterations, run.env.ls_iterations) == (0, 0)


def test_overrides_reach_the_dataclasses():
    run, cfg = configs(["algo=ppo", "algo.gae_lambda=0.9", "seeds=3", "total_steps=65536"])
    assert cfg.gae_lambda == 0.9 and run.seeds == 3 and cfg.total_steps == 65536


BAD = [
    (["algo=ppo", "algo.num_minibatches=7"], "algo.num_minibatches"),
    (["algo=ppo", "algo.learning_rate=-1e-3"], "algo.learning_rate"),
    (["algo=ppo", "algo.learning_rate=fast"], "algo.learning_rate"),
    (["seeds=0"], "seeds"),
    (["seeds=-2"], "seeds"),
    (["seeds=2.5"], "seeds"),
    (["env.name=walker2d"], "env.name"),
    (["env.model=dm_control"], "env.model"),
    (["env.episode_length=0"], "env.episode_length"),
    (["algo=ppo", "algo.gamma=1.5"], "algo.gamma"),
    (["algo=ppo", "algo.gae_lambda=-0.1"], "algo.gae_lambda"),
    (["algo=ppo", "algo.clip_eps=0"], "algo.clip_eps"),
    (["algo=ppo", "algo.num_epochs=0"], "algo.num_epochs"),
    (["algo=ppo", "algo.activation=sigmoid"], "algo.activation"),
    (["algo=ppo", "algo.actor_hidden=[]"], "algo.actor_hidden"),
    (["algo=ppo", "algo.variant=base"], "algo.variant"),
    (["algo=ppo", "algo.total_steps=100"], "algo.total_steps"),
    (["algo=ppo", "algo.normalize_obs=maybe"], "algo.normalize_obs"),
    (["algo=ppo", "+algo.batch_size=64"], "algo.batch_size"),
    (["algo=sac", "algo.tau=2"], "algo.tau"),
    (["algo=sac", "algo.batch_size=0"], "algo.batch_size"),
    (["algo=sac", "algo.buffer_size=100"], "algo.buffer_size"),
    (["algo=sac", "algo.warmup_steps=1500"], "algo.warmup_steps"),
    (["algo=sac", "algo.log_every=1001", "algo.num_envs=2"], "algo.log_every"),
    (["algo=sac", "+algo.rollout_steps=8"], "algo.rollout_steps"),
    (["algo=sac", "algo.updates_per_step=0"], "algo.updates_per_step"),
    (["algo=sac", "algo.alpha_learning_rate=-1e-4"], "algo.alpha_learning_rate"),
    (["chunk_iterations=-1"], "chunk_iterations"),
]


@pytest.mark.parametrize("overrides,field", BAD, ids=[" ".join(o) for o, _ in BAD])
def test_bad_values_name_their_field(overrides, field):
    with pytest.raises(ConfigError) as info:
        configs(overrides)
    assert field in str(info.value)


@pytest.mark.parametrize(
    "overrides", [["algo=a2c"], ["env=walker"], ["nonsense=1"], ["experiment=paper_td3_hopper"]]
)
def test_unknown_groups_and_keys_are_refused_by_hydra(overrides):
    with pytest.raises((HydraException, OmegaConfBaseException)) as info:
        configs(overrides)
    assert overrides[0].split("=")[0] in str(info.value)


def test_tuned_ppo_halfcheetah_starts_from_std_0135_and_its_std_1_runs_stay_reproducible():
    _, cfg = configs(["experiment=tuned_ppo_halfcheetah"])
    assert (cfg.init_std, cfg.learn_std) == (0.135, True)
    # the GPU runs measured from std 1.0 before session 23 keep it in their run files
    for name in ("runs_gpu_a.txt", "runs_gpu_c.txt", "runs_gpu_c_cap.txt"):
        rows = [r for r in gpu_runs(name) if r[0].startswith("tuned_ppo_hal")]
        assert rows, name
        for _, _, overrides in rows:
            assert configs(overrides)[1].init_std == 1.0, name


@pytest.mark.parametrize(
    "env,runs_file", [("halfcheetah", "runs_gpu_study.txt"), ("hopper", "runs_gpu_q.txt")]
)
def test_tuned_sac_presets_are_the_64x64_runs_the_gpu_measured(env, runs_file):
    [(_, _, overrides)] = [r for r in gpu_runs(runs_file) if r[0] == f"paper_sac_{env}_x64_4x8"]
    tuned = configs([f"experiment=tuned_sac_{env}"])
    assert tuned == configs(overrides)
    cfg = tuned[1]
    assert (cfg.num_envs, cfg.updates_per_step, cfg.batch_size, cfg.learning_rate) == (
        64,
        64,
        256,
        3e-4,
    )
    # the Brax-like form keeps its own hyperparameters under its own name
    _, brax = configs([f"experiment=brax_sac_{env}"])
    assert (brax.num_envs, brax.updates_per_step, brax.batch_size, brax.learning_rate) == (
        128,
        16,
        512,
        6e-4,
    )
