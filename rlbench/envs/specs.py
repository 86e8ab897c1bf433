"""What tells Gymnasium's v4 locomotion tasks apart (``LocomotionSpec``), one record per body,
every number mirroring gymnasium/envs/mujoco/{hopper,half_cheetah,walker2d,ant}_v4.py: frame
skip, reward weights, healthy checks, reset noise and observation layout; and the model files,
the ones the installed gymnasium package ships (never copied)."""

from __future__ import annotations

import os
from dataclasses import dataclass, replace

INFO_KEYS = (
    "forward_reward",
    "ctrl_cost",
    "healthy_reward",
    "x_position",
    "x_velocity",
    "torso_height",
    "torso_angle",
)


def gymnasium_asset(filename: str) -> str:
    """Path of a model file inside the installed gymnasium package."""
    import gymnasium

    path = os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets", filename)
    if not os.path.exists(path):
        raise FileNotFoundError(f"gymnasium does not ship {filename!r} (looked at {path})")
    return path


@dataclass(frozen=True)
class LocomotionSpec:
    """Everything that tells the v4 locomotion tasks apart."""

    xml: str
    frame_skip: int
    ctrl_cost_weight: float
    reset_noise_scale: float
    qvel_noise: str  # "uniform" (Hopper, Walker2d) or "normal" (HalfCheetah, Ant), as gymnasium
    obs_qvel_clip: float | None  # Hopper and Walker2d clip observed velocities to [-10, 10]
    healthy_reward: float
    terminate_when_unhealthy: bool
    healthy_state_range: tuple[float, float] | None = (-100.0, 100.0)  # qpos, qvel [2:]; Hopper
    healthy_z_range: tuple[float, float] = (0.7, float("inf"))
    healthy_angle_range: tuple[float, float] | None = (-0.2, 0.2)  # qpos[2]; None: no check
    forward_reward_weight: float = 1.0
    obs_skip_qpos: int = 1  # leading qpos left out of the observation: x (Ant: x and y)
    z_index: int = 1  # qpos index of the torso height (Ant's free joint: 2)
    # Ant: its z range includes its bounds and the whole state must be finite
    healthy_inclusive: bool = False
    planar: bool = True  # the torso angle is qpos[2]; else (Ant) the tilt of its up axis
    # Ant's forward velocity is its torso body's, read from xpos as gymnasium reads it (the
    # positions of the last substep's forward pass); the planar bodies' is qpos[0]'s
    x_from_torso: bool = False
    # give plane-capsule contacts MuJoCo's frames, not MJX's (rlbench/envs/contact_frames.py):
    # needed where a leg can touch the floor steeply in any direction (Ant); a body in the x-z
    # plane gets the same friction pyramid from both, and keeps MJX's collider
    mujoco_capsule_frames: bool = False


HOPPER_V4 = LocomotionSpec(
    xml="hopper.xml",
    frame_skip=4,
    ctrl_cost_weight=1e-3,
    reset_noise_scale=5e-3,
    qvel_noise="uniform",
    obs_qvel_clip=10.0,
    healthy_reward=1.0,
    terminate_when_unhealthy=True,
)

HALFCHEETAH_V4 = LocomotionSpec(
    xml="half_cheetah.xml",
    frame_skip=5,
    ctrl_cost_weight=0.1,
    reset_noise_scale=0.1,
    qvel_noise="normal",
    obs_qvel_clip=None,
    healthy_reward=0.0,
    terminate_when_unhealthy=False,
)

# Walker2d-v4 is Hopper-v4's task on another body, without the state-range check
WALKER2D_V4 = replace(
    HOPPER_V4,
    xml="walker2d.xml",
    healthy_state_range=None,
    healthy_z_range=(0.8, 2.0),
    healthy_angle_range=(-1.0, 1.0),
)

# Ant-v4 keeps HalfCheetah-v4's frame skip and reset noise; it can fall, and its free joint
# changes what the observation leaves out and how height, heading and velocity are read
ANT_V4 = replace(
    HALFCHEETAH_V4,
    xml="ant.xml",
    ctrl_cost_weight=0.5,
    healthy_reward=1.0,
    terminate_when_unhealthy=True,
    healthy_state_range=None,
    healthy_z_range=(0.2, 1.0),
    healthy_angle_range=None,
    obs_skip_qpos=2,
    z_index=2,
    healthy_inclusive=True,
    planar=False,
    x_from_torso=True,
    mujoco_capsule_frames=True,
)

SPECS = {"hopper": HOPPER_V4, "halfcheetah": HALFCHEETAH_V4, "walker2d": WALKER2D_V4, "ant": ANT_V4}
