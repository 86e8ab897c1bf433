import numpy as np

from rlbench.analysis.gaits import (
    CHEETAH_LABELS,
    HOPPER_LABELS,
    GaitThresholds,
    count_labels,
    label_halfcheetah,
    label_hopper,
)

T = 1000


def cheetah(v, angle):
    return {"x_velocity": np.full(T, v), "torso_angle": np.asarray(angle) * np.ones(T)}


def test_halfcheetah_labels():
    rng = np.random.default_rng(0)
    wobble = 0.2 * np.sin(np.linspace(0, 60, T))
    assert label_halfcheetah(cheetah(5.0, wobble)) == "forward"
    assert label_halfcheetah(cheetah(-3.0, wobble)) == "reverse"
    assert label_halfcheetah(cheetah(0.05 * rng.normal(), wobble)) == "stationary"
    # running on its back, fast: the flip wins over the speed
    assert label_halfcheetah(cheetah(4.0, np.full(T, np.pi))) == "flipped"
    # tumbling: rotating through full turns, the unwrapped angle grows without bound
    assert label_halfcheetah(cheetah(1.0, np.linspace(0, 8 * np.pi, T))) == "flipped"
    # a brief excursion past upright is not a flip
    brief = wobble.copy()
    brief[:100] = 2.0
    assert label_halfcheetah(cheetah(5.0, brief)) == "forward"
    assert label_halfcheetah(cheetah(5.0, brief), GaitThresholds(flip_fraction=0.05)) == "flipped"


def hopper(steps, v, fell):
    term = np.zeros(steps)
    term[-1] = float(fell)
    return {"x_velocity": np.full(steps, v), "terminated": term}


def test_hopper_labels():
    assert label_hopper(hopper(T, 2.0, False), T) == "sustained hopping"
    assert label_hopper(hopper(T, 0.0, False), T) == "standing"
    assert label_hopper(hopper(400, 1.5, True), T) == "stable then fell"
    assert label_hopper(hopper(30, 0.5, True), T) == "never stable"
    assert label_hopper(hopper(30, 0.5, True), T, GaitThresholds(stable_steps=20)) == (
        "stable then fell"
    )


def test_counts_read_like_the_study():
    labels = ["forward", "forward", "reverse", "forward", "flipped"]
    assert count_labels(labels, CHEETAH_LABELS) == "3/5 forward, 1/5 reverse, 1/5 flipped"
    assert count_labels(["never stable"] * 2, HOPPER_LABELS) == "2/2 never stable"


def test_walker2d_and_ant_labels():
    from rlbench.analysis.gaits import label

    T = 1000
    walk = {"x_velocity": np.full(T, 1.0), "torso_angle": np.zeros(T), "terminated": np.zeros(T)}
    assert label("walker2d", walk, T)[0] == "sustained walking"
    fell = {k: v[:300] for k, v in walk.items()}
    fell["terminated"] = np.r_[np.zeros(299), 1.0]
    assert label("walker2d", fell, T)[0] == "stable then fell"
    assert label("ant", walk, T)[0] == "forward"
    assert label("ant", fell, T)[0] == "fell"
    upside_down = {**walk, "torso_angle": np.full(T, 3.0)}  # the tilt from vertical, rad
    assert label("ant", upside_down, T)[0] == "flipped"
    assert label("ant", {**walk, "x_velocity": np.zeros(T)}, T) == (
        "stationary",
        label("ant", walk, T)[1],
    )
