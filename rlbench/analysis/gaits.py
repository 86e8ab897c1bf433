"""Behaviour labels from a rollout of a final policy, replacing the study's reading of videos.

A trajectory is a dict of per-step arrays [T] taken from the environment's info (``x_velocity``,
``torso_angle``, ``torso_height``) for one episode, plus ``terminated`` (did it end by falling)
and the time limit. The thresholds below are the documented defaults; all are configurable.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import numpy as np

CHEETAH_LABELS = ("forward", "reverse", "flipped", "stationary")
HOPPER_LABELS = ("sustained hopping", "stable then fell", "never stable", "standing")


@dataclass(frozen=True)
class GaitThresholds:
    # HalfCheetah
    speed: float = 0.5  # m/s: mean |x velocity| below this is "stationary"
    flip_angle: float = np.pi / 2  # rad: torso rotated past upright (lying on its back or side)
    flip_fraction: float = 0.3  # share of the episode spent past flip_angle to count as flipped
    # Hopper
    stable_steps: int = 100  # an episode shorter than this (0.8 s) never found its balance
    hop_speed: float = 0.2  # m/s: a full-length episode slower than this is "standing"


DEFAULT_THRESHOLDS = GaitThresholds()


def label_halfcheetah(traj: dict, th: GaitThresholds = DEFAULT_THRESHOLDS) -> str:
    angle = np.asarray(traj["torso_angle"], dtype=np.float64)
    # the angle is a hinge's unwrapped value: bring it to (-pi, pi] before judging "past upright"
    wrapped = np.angle(np.exp(1j * angle))
    if np.mean(np.abs(wrapped) > th.flip_angle) >= th.flip_fraction:
        return "flipped"
    v = float(np.mean(traj["x_velocity"]))
    if v >= th.speed:
        return "forward"
    if v <= -th.speed:
        return "reverse"
    return "stationary"


def label_hopper(traj: dict, episode_length: int, th: GaitThresholds = DEFAULT_THRESHOLDS) -> str:
    steps = len(traj["x_velocity"])
    fell = bool(np.any(traj["terminated"]))
    if fell and steps < th.stable_steps:
        return "never stable"
    if fell or steps < episode_length:
        return "stable then fell"
    return "sustained hopping" if np.mean(traj["x_velocity"]) >= th.hop_speed else "standing"


def count_labels(labels: list[str], order: tuple[str, ...]) -> str:
    """'3/5 forward, 1/5 reverse, 1/5 flipped' (labels that never occur are left out)."""
    counts = Counter(labels)
    n = len(labels)
    return ", ".join(f"{counts[k]}/{n} {k}" for k in order if counts[k])
