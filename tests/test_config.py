"""Bad input fails before anything compiles, with a message naming the field and what is allowed;
the presets build with the values their comments state."""

import dataclasses
import os

import pytest

from rlbench import config as C
from rlbench.algos.ppo import PPOConfig
from rlbench.algos.sac import SACConfig
from rlbench.config import RunConfig, build_configs, config_dict
from rlbench.config import help as config_help
from rlbench.config import hydra as cli


def configs(overrides):
    return cli.build(overrides)[:2]


@pytest.mark.parametrize(
    "algo,env",
    [(a, e) for a in ("ppo", "ppo_base", "sac") for e in ("hopper", "halfcheetah")],
)
def test_every_paper_preset_builds_with_the_study_values(algo, env):
    run, cfg = configs([f"experiment=paper_{algo}_{env}"])
    assert run.algo == algo and run.env.name == env and run.seeds == 5
    assert cfg.total_steps == 1_000_000 and cfg.learning_rate == 3e-4 and cfg.gamma == 0.99
    assert (run.env.solver_iterations, run.env.ls_iterations) == (0, 0)  # the model file's
    if algo == "sac":
        assert (cfg.tau, cfg.batch_size, cfg.buffer_size) == (0.005, 256, 1_000_000)
        assert cfg.num_envs == 1 and cfg.updates_per_step == 1
    else:
        assert (cfg.clip_eps, cfg.init_std, cfg.learn_std) == (0.2, 0.5, False)
        assert cfg.actor_hidden == (64, 64) and cfg.activation == "relu"
        assert cfg.rollout_steps == 2048 and cfg.num_envs == 1
    if algo == "ppo":
        assert (cfg.gae_lambda, cfg.num_epochs, cfg.vf_coef, cfg.ent_coef) == (0.95, 10, 0.5, 0.01)
        assert cfg.minibatch_size == 2048 // 32 and cfg.variant == "gae"
    if algo == "ppo_base":
        assert cfg.variant == "base" and cfg.num_minibatches == 1


GPU_PRESETS = [
    "tuned_ppo_hopper",
    "tuned_ppo_halfcheetah",
    "tuned_sac_hopper",
    "tuned_sac_halfcheetah",
    "brax_sac_hopper",
    "brax_sac_halfcheetah",
    *(f"fast_sac_{env}" for env in ("hopper", "halfcheetah", "walker2d", "ant")),
]


@pytest.mark.parametrize("name", ["quick", *GPU_PRESETS, "zoo_ppo_halfcheetah"])
def test_other_presets_build(name):
    algo = "sac" if "sac" in name else "ppo"
    run, _ = configs([f"algo={algo}", f"experiment={name}"])
    assert run.algo == algo


@pytest.mark.parametrize("name", GPU_PRESETS)
def test_gpu_presets_cap_the_solver_and_solver_model_undoes_it(name):
    run, _ = configs([f"experiment={name}"])
    assert (run.env.solver_iterations, run.env.ls_iterations) == (4, 8)
    run, _ = configs([f"experiment={name}", "solver=model"])
    assert (run.env.solver_iterations, run.env.ls_iterations) == (0, 0)
    run, _ = configs(["solver=capped"])
    assert (run.env.solver_iterations, run.env.ls_iterations) == (4, 8)


# what a body's fast SAC preset changes from HalfCheetah's recipe, and nothing else
FAST_SAC_CHANGES = {
    "hopper": {
        "updates_per_step": 64,
        "batch_size": 1024,
        "eval_every": 3,
        "total_steps": 3_072_000,
    }
}


@pytest.mark.parametrize("env", ["hopper", "halfcheetah", "walker2d", "ant"])
def test_fast_sac_is_one_recipe_on_every_body(env):
    """The four fast SAC presets are one recipe: 1,024 environments, 4 updates of 4,096 per
    vectorised step (an update-to-data ratio below one), 3-step returns, layer-normalised
    critics; Walker2d and Ant change only the environment, Hopper also makes 64 updates of
    1,024 (each sample reused 64 times, not 16) over 30 iterations instead of 100."""
    run, fast = configs([f"experiment=fast_sac_{env}"])
    _, base = configs(["experiment=fast_sac_halfcheetah"])
    changes = FAST_SAC_CHANGES.get(env, {})
    assert run.env.name == env and fast == dataclasses.replace(base, **changes)
    assert (base.num_envs, base.updates_per_step, base.batch_size, base.n_step) == (
        1024,
        4,
        4096,
        3,
    )
    assert base.updates_per_step < base.num_envs and base.critic_layer_norm
    iterations = 30 if env == "hopper" else 100
    assert fast.total_steps == iterations * fast.log_every
    reuse = fast.updates_per_step * fast.batch_size / fast.num_envs
    assert reuse == (64 if env == "hopper" else 16)


@pytest.mark.parametrize("env", ["hopper", "halfcheetah"])
def test_tuned_sac_is_the_study_sac_from_64_environments(env):
    _, tuned = configs([f"experiment=tuned_sac_{env}"])
    _, study = configs([f"experiment=paper_sac_{env}"])
    assert (tuned.num_envs, tuned.updates_per_step) == (64, 64)
    same = ("learning_rate", "batch_size", "buffer_size", "gamma", "tau", "actor_hidden")
    assert all(getattr(tuned, k) == getattr(study, k) for k in same)
    # one gradient update per environment step, as in the study
    assert tuned.updates_per_step == tuned.num_envs * study.updates_per_step // study.num_envs
    _, brax = configs([f"experiment=brax_sac_{env}"])
    assert (brax.num_envs, brax.updates_per_step, brax.batch_size, brax.learning_rate) == (
        128,
        16,
        512,
        6e-4,
    )


def test_tuned_ppo_halfcheetah_starts_from_std_0135():
    _, cfg = configs(["experiment=tuned_ppo_halfcheetah"])
    assert (cfg.init_std, cfg.learn_std, cfg.num_envs, cfg.rollout_steps) == (0.135, True, 2048, 16)


def test_overrides_reach_the_dataclasses():
    run, cfg = configs(["algo=ppo", "algo.gae_lambda=0.9", "seeds=3", "total_steps=65536"])
    assert cfg.gae_lambda == 0.9 and run.seeds == 3 and cfg.total_steps == 65536


def test_the_dataclasses_are_the_one_source_of_defaults():
    """With no overrides, hydra composes exactly the dataclasses' defaults."""
    run, cfg = configs([])
    assert cfg == PPOConfig() and dataclasses.replace(run, env=RunConfig().env) == RunConfig()
    _, sac = configs(["algo=sac"])
    assert sac == SACConfig()
    assert sac.target_entropy is None and sac.alpha_learning_rate is None  # null: derived


def test_config_yaml_round_trips():
    run, cfg = configs(["experiment=tuned_sac_hopper", "seeds=3"])
    assert build_configs(config_dict(run, cfg)) == (run, cfg)


def test_the_table_of_algorithms_is_what_the_command_line_offers():
    assert set(C.algorithms()) == {"ppo", "ppo_base", "sac"}
    for name, spec in C.algorithms().items():
        mod = spec.load()
        for export in ("init", "update", "policy_of", "act_policy", "memory_bytes"):
            assert callable(getattr(mod, export)), (name, export)


BAD = [
    (["algo=ppo", "algo.num_minibatches=7"], "algo.num_minibatches"),
    (["algo=ppo", "algo.learning_rate=-1e-3"], "algo.learning_rate"),
    (["algo=ppo", "algo.learning_rate=fast"], "algo.learning_rate"),
    (["algo=ppo", "algo.learning_rate=inf"], "algo.learning_rate"),
    (["algo=sac", "algo.tau=nan"], "algo.tau"),
    (["seeds=0"], "seeds"),
    (["seeds=-2"], "seeds"),
    (["seeds=2.5"], "seeds"),
    (["seeds=true"], "seeds"),
    (["seed=18446744073709551616"], "seed"),
    (["seed=-1"], "seed"),
    (["out_dir="], "out_dir"),
    (["chunk_iterations=2.5"], "chunk_iterations"),
    (["env.name=humanoid"], "env.name"),
    (["env.model=dm_control"], "env.model"),
    (["env.episode_length=0"], "env.episode_length"),
    (["env.episode_length=1e10"], "env.episode_length"),
    (["env.episode_length=10000000"], "env.episode_length"),
    (["algo=ppo", "algo.gamma=1.5"], "algo.gamma"),
    (["algo=ppo", "algo.gae_lambda=-0.1"], "algo.gae_lambda"),
    (["algo=ppo", "algo.clip_eps=0"], "algo.clip_eps"),
    (["algo=ppo", "algo.num_epochs=0"], "algo.num_epochs"),
    (["algo=ppo", "algo.activation=sigmoid"], "algo.activation"),
    (["algo=ppo", "algo.actor_hidden=[]"], "algo.actor_hidden"),
    (["algo=ppo", "algo.variant=base"], "algo.variant"),
    (["algo=ppo", "algo.total_steps=100"], "algo.total_steps"),
    (["total_steps=1000000000000000"], "algo.total_steps"),
    (["algo=sac", "total_steps=2000000000", "algo.log_every=1000"], "algo.total_steps"),
    (["algo=ppo", "algo.normalize_obs=maybe"], "algo.normalize_obs"),
    (["algo=ppo", "algo.batch_size=64"], "algo.batch_size"),
    (["algo=sac", "algo.tau=2"], "algo.tau"),
    (["algo=sac", "algo.batch_size=0"], "algo.batch_size"),
    (["algo=sac", "algo.buffer_size=100"], "algo.buffer_size"),
    (["algo=sac", "algo.warmup_steps=1500"], "algo.warmup_steps"),
    (["algo=sac", "total_steps=5000", "algo.warmup_steps=5000"], "algo.warmup_steps"),
    (["algo=sac", "algo.log_every=1001", "algo.num_envs=2"], "algo.log_every"),
    (["algo=sac", "algo.rollout_steps=8"], "algo.rollout_steps"),
    (["algo=sac", "algo.updates_per_step=0"], "algo.updates_per_step"),
    (["algo=sac", "algo.alpha_learning_rate=-1e-4"], "algo.alpha_learning_rate"),
    (["chunk_iterations=-1"], "chunk_iterations"),
    (["devices=0"], "devices"),
    (["matmul_precision=tf32"], "matmul_precision"),
    (["experiment=paper_ppo_hopper", "algo=sac"], "experiment=paper_ppo_hopper"),
    (["experiment=tuned_sac_hopper", "algo=ppo"], "experiment=tuned_sac_hopper"),
    (["algo=a2c"], "algo=a2c"),
    (["env=walker"], "env=walker"),
    (["nonsense=1"], "nonsense"),
    (["experiment=paper_td3_hopper"], "experiment=paper_td3_hopper"),
]


@pytest.mark.parametrize("overrides,field", BAD, ids=[" ".join(o) for o, _ in BAD])
def test_bad_values_name_their_field(overrides, field):
    with pytest.raises(cli.CommandLineError) as info:
        configs(overrides)
    message = str(info.value)
    assert field in message and "\n" not in message, message


def test_help_is_generated_from_the_fields_and_their_help():
    text = config_help.help_text()
    assert "algo.gae_lambda=0.95" in text and "GAE lambda" in text
    assert "algo.target_entropy=null" in text and "minus the action dimension" in text
    assert "seeds=5" in text and "deterministic=false" in text
    # every field of every record has its help line (rlbench.config.option)
    for cls in (C.RunConfig, C.EnvConfig, PPOConfig, SACConfig):
        missing = [k for k, v in config_help.field_help(cls).items() if not v]
        assert not missing, (cls.__name__, missing)


def test_help_names_every_preset_file():
    """The experiment group lists configs/experiment/ itself: each file is a listed name or a
    listed <name>_<env> pattern with one of the environments."""
    from rlbench.envs import ENV_NAMES

    line = next(x for x in config_help.help_text().splitlines() if x.startswith("  experiment"))
    listed = line.split(None, 1)[1].split(" | ")
    folder = os.path.join(os.path.dirname(os.path.dirname(__file__)), "configs", "experiment")
    for f in os.listdir(folder):
        stem = f.removesuffix(".yaml")
        covered = stem in listed or any(
            stem == p.replace("<env>", e) for p in listed for e in ENV_NAMES
        )
        assert covered, (stem, listed)
