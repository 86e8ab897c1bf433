"""Saved policies played again: loading a run's policy, MJX rollouts, Gymnasium's own
environments, and robustness to perturbed bodies."""
