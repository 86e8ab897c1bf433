"""rlbench: PPO and SAC on MuJoCo-MJX Hopper and HalfCheetah, every seed in one XLA program."""

__version__ = "0.1.0"
