"""A study's cost model and critical path: what a run is predicted to cost before it starts
(from an earlier run of the same shapes, else the structural model), the longest run first,
the others' share of the card, and the prediction drawn beside what was measured."""

import dataclasses

import numpy as np
import pytest

from rlbench.analysis import timeline
from rlbench.config import hydra as cli
from rlbench.studies import costs, steps
from rlbench.studies.plan import make_plan, parse


def built(*overrides):
    return cli.build(list(overrides))[:2]


def test_the_calls_of_an_iteration_come_from_the_config():
    """SAC: each vectorised step is followed by updates_per_step updates; PPO: epochs of
    minibatches after its rollout's steps."""
    _, sac = built(
        "experiment=paper_sac_hopper",
        "algo.num_envs=64",
        "algo.log_every=6400",
        "algo.warmup_steps=6400",
    )
    assert costs.env_steps_per_iteration(sac) == 100
    assert costs.updates_per_iteration(sac) == 100 * sac.updates_per_step
    _, ppo = built("experiment=tuned_ppo_hopper")
    assert costs.env_steps_per_iteration(ppo) == ppo.rollout_steps == 16
    assert costs.updates_per_iteration(ppo) == ppo.num_epochs * ppo.num_minibatches == 128


def test_an_earlier_run_of_the_same_shapes_predicts_in_proportion_to_its_iterations():
    run_cfg, cfg = built("algo=ppo", "env=pointmass", "seeds=2", "total_steps=40960")
    table = {}
    summary = {"iterations": cfg.num_iterations, "compile_seconds": 7.0, "run_seconds": 20.0}
    costs.record(table, run_cfg, cfg, "NVIDIA H100 80GB HBM3", summary)
    # twice the steps and another learning rate: the same programs, twice the training
    longer = built(
        "algo=ppo", "env=pointmass", "seeds=2", "total_steps=81920", "algo.learning_rate=1e-3"
    )
    got = costs.predict(*longer, "NVIDIA H100 80GB HBM3", table)
    assert got.source == "measured" and got.compile_s == 7.0
    np.testing.assert_allclose(got.train_s, 40.0)
    # more seeds, or another card, are other fingerprints: the model answers
    assert (
        costs.predict(
            *built("algo=ppo", "env=pointmass", "seeds=4", "total_steps=40960"),
            "NVIDIA H100 80GB HBM3",
            table,
        ).source
        == "model"
    )
    assert costs.predict(run_cfg, cfg, "NVIDIA H200", table).source == "model"


def test_the_model_fits_its_latencies_to_the_runs_it_has_seen():
    """Seconds per iteration = updates x update latency + env steps x step latency, fitted by
    least squares over the table's runs on the device; the defaults where it has too few."""
    device = "NVIDIA H100 80GB HBM3"
    table = {"runs": {}}
    for i, (u, e) in enumerate([(100, 10), (400, 10), (100, 50)]):
        table["runs"][str(i)] = {
            "device": device,
            "iterations": 10,
            "updates_per_iteration": u,
            "env_steps_per_iteration": e,
            "compile_s": 30.0 + i,
            "run_s": 10 * (u * 3e-4 + e * 2e-3),
        }
    p = costs.fit(table, device)
    np.testing.assert_allclose([p["update"], p["env_step"]], [3e-4, 2e-3], rtol=1e-9)
    assert p["compile"] == 31.0
    assert costs.fit(table, "NVIDIA H200") == costs.DEFAULTS["gpu"]
    assert costs.fit({}, "cpu") == costs.DEFAULTS["cpu"]


def test_evaluations_are_counted_and_cost_a_time_limit_of_steps_each():
    """A run evaluates every eval_every-th iteration and its last; each evaluation is the time
    limit's worth of vectorised steps, fitted and predicted with the training steps' latency."""
    run_cfg, cfg = built("algo=ppo", "env=pointmass", "total_steps=20480")  # 10 iterations
    assert cfg.num_iterations == 10
    every = {k: dataclasses.replace(cfg, eval_every=k) for k in (1, 3, 5, 20)}
    assert [costs.evaluations(every[k]) for k in (1, 3, 5, 20)] == [10, 4, 2, 1]
    assert costs.evaluations(every[3], 7) == 2  # a run stopped at 7 made no final evaluation
    device = "NVIDIA H100 80GB HBM3"
    length = run_cfg.env.episode_length
    u, e = costs.updates_per_iteration(cfg), costs.env_steps_per_iteration(cfg)
    table = {"runs": {}}
    for i, (k, n) in enumerate([(1, 10), (5, 10), (3, 7)]):
        evals = costs.evaluations(every[k], n)
        table["runs"][str(i)] = {
            "device": device,
            "iterations": n,
            "updates_per_iteration": u,
            "env_steps_per_iteration": e,
            "evaluations": evals,
            "eval_steps": length,
            "compile_s": 5.0,
            "run_s": n * u * 3e-4 + (n * e + evals * length) * 2e-3,
        }
    p = costs.fit(table, device)
    np.testing.assert_allclose([p["update"], p["env_step"]], [3e-4, 2e-3], rtol=1e-9)
    a, b = (costs.predict(run_cfg, every[k], device, table) for k in (1, 20))
    assert a.source == b.source == "model"
    np.testing.assert_allclose(a.train_s - b.train_s, 9 * length * 2e-3, rtol=1e-9)
    # a measured run answers only runs that evaluate as often
    costs.record(
        table,
        run_cfg,
        every[5],
        device,
        {"iterations": 10, "compile_seconds": 1.0, "run_seconds": 2.0},
    )
    assert costs.predict(run_cfg, every[5], device, table).source == "measured"
    assert costs.predict(run_cfg, every[1], device, table).source == "model"


def test_the_longest_run_starts_first_and_the_others_yield_the_card(tmp_path):
    """The paper study on an H100 with nothing measured: its SAC runs (a million dependent
    updates) are predicted longest and start first; with critical=priority every other training
    run is a below-normal MPS client, with critical=threads:30 capped at 30% of the SMs."""
    own, extra = parse(["study=paper", "seeds=2", "critical=priority", "videos=false"])
    plan = make_plan(own, extra)
    from rlbench.studies.plan import check

    configs = check(plan)
    predicted = {k: costs.predict(*configs[k], "NVIDIA H100 80GB HBM3", {}) for k in plan.runs}
    first = steps.order(plan, predicted)[0]
    assert first.startswith("sac_") and predicted[first].total_s == max(
        c.total_s for c in predicted.values()
    )
    train = [
        j for j in steps.make_jobs(plan, configs, str(tmp_path), predicted) if "/train" in j.name
    ]
    assert train[0].name == f"{first}/train" and train[0].env == {}
    assert all(j.env == {"CUDA_MPS_CLIENT_PRIORITY": "1"} for j in train[1:])
    threads = dataclasses.replace(plan, critical="threads:30")
    train = [
        j for j in steps.make_jobs(threads, configs, str(tmp_path), predicted) if "/train" in j.name
    ]
    assert all(j.env == {"CUDA_MPS_ACTIVE_THREAD_PERCENTAGE": "30"} for j in train[1:])
    plain = [
        j
        for j in steps.make_jobs(
            dataclasses.replace(plan, critical="none"), configs, str(tmp_path), predicted
        )
        if "/train" in j.name
    ]
    assert all(j.env == {} for j in plain)
    assert [
        j.name for j in steps.make_jobs(plan, configs, str(tmp_path)) if "/train" in j.name
    ] == [f"{k}/train" for k in plan.runs]  # nothing predicted: the study file's order


@pytest.mark.parametrize("value", ["fast", "threads", "threads:0", "threads:101", "threads:x"])
def test_a_bad_critical_setting_is_refused_in_one_line(value):
    with pytest.raises(cli.CommandLineError, match="critical must be one of none, priority"):
        parse([f"critical={value}"])


def test_the_timeline_draws_the_prediction_beside_what_was_measured(tmp_path):
    row = {
        "queued": 0.0,
        "train": [5.0, 125.0],
        "compiled": 35.0,
        "predicted": {"compile_s": 40.0, "train_s": 70.0, "source": "model", "total_s": 110.0},
    }
    assert timeline.predicted_ends(row) == (45.0, 115.0)
    assert timeline.predicted_ends({"train": [5.0, 125.0]}) is None
    session = {"timeline": {"sac_hopper": row}, "seconds": 130.0, "device": "cpu"}
    path = timeline.draw(session, 14.0, "a study", str(tmp_path / "timeline.png"))
    assert path and (tmp_path / "timeline.png").stat().st_size > 1000


def test_the_table_round_trips_and_an_unreadable_one_is_empty(tmp_path, monkeypatch):
    monkeypatch.setenv("RLBENCH_COST_TABLE", str(tmp_path / "t" / "costs.json"))
    costs.save({"runs": {"k": {"run_s": 1.0}}})
    assert costs.load() == {"runs": {"k": {"run_s": 1.0}}}
    (tmp_path / "bad.json").write_text("{not json")
    assert costs.load(str(tmp_path / "bad.json")) == {}
    assert costs.load(str(tmp_path / "missing.json")) == {}


def test_the_gpu_defaults_predict_the_study_sac_run_alone_on_an_h100():
    """With no table, the structural model's GPU latencies give the study SAC's 5-seed Hopper
    run (1M steps, 64 environments x 64 updates, 6 evaluations) about the training seconds it
    took alone on an H100 (benchmarks/results/sac_speed_h100.json's whole run): its updates and
    its physics each hold about half of them, so a default that left either out errs by 2x."""
    import json
    import os

    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    with open(os.path.join(root, "benchmarks", "results", "sac_speed_h100.json")) as f:
        [run] = [r for r in json.load(f)["rows"] if r["part"] == "train"]
    run_cfg, cfg = built("experiment=tuned_sac_hopper")
    assert run_cfg.seeds == run["seeds"] == 5 and cfg.total_steps >= run["env_steps_per_seed"]
    got = costs.predict(run_cfg, cfg, "NVIDIA H100 80GB HBM3", {})
    assert got.source == "model"
    np.testing.assert_allclose(got.train_s, run["rlbench_train_s"], rtol=0.1)
    updates, steps_ = costs._sequential(costs._shape(run_cfg, cfg, cfg.num_iterations))
    physics = steps_ * costs.DEFAULTS["gpu"]["env_step"]
    assert 0.3 < physics / got.train_s < 0.7
