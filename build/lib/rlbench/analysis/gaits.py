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
WALKER_LABELS = ("sustained walking", "stable then fell", "never stable", "standing")
ANT_LABELS = ("forward", "reverse", "flipped", "stationary", "fell")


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


def label_walker2d(traj: dict, episode_length: int, th: GaitThresholds = DEFAULT_THRESHOLDS):
    """Walker2d ends its episode by falling as Hopper does; its full-length gait is walking."""
    label = label_hopper(traj, episode_length, th)
    return "sustained walking" if label == "sustained hopping" else label


def label_ant(traj: dict, th: GaitThresholds = DEFAULT_THRESHOLDS) -> str:
    """Ant: "fell" where its episode ended unhealthy (torso below 0.2 or above 1.0), "flipped"
    where its torso's up axis pointed below the horizon (``torso_angle`` is that tilt, 0 to pi)
    for flip_fraction of the episode, else by its mean forward velocity as HalfCheetah."""
    if np.any(traj["terminated"]):
        return "fell"
    tilt = np.asarray(traj["torso_angle"], dtype=np.float64)
    if np.mean(tilt > th.flip_angle) >= th.flip_fraction:
        return "flipped"
    v = float(np.mean(traj["x_velocity"]))
    return "forward" if v >= th.speed else "reverse" if v <= -th.speed else "stationary"


def label(env: str, traj: dict, episode_length: int, th: GaitThresholds = DEFAULT_THRESHOLDS):
    """The label of one episode of ``env`` and the order its labels are counted in."""
    if env == "hopper":
        return label_hopper(traj, episode_length, th), HOPPER_LABELS
    if env == "walker2d":
        return label_walker2d(traj, episode_length, th), WALKER_LABELS
    if env == "ant":
        return label_ant(traj, th), ANT_LABELS
    return label_halfcheetah(traj, th), CHEETAH_LABELS


def count_labels(labels: list[str], order: tuple[str, ...]) -> str:
    """'3/5 forward, 1/5 reverse, 1/5 flipped' (labels that never occur are left out)."""
    counts = Counter(labels)
    n = len(labels)
    return ", ".join(f"{counts[k]}/{n} {k}" for k in order if counts[k])
