"""A whole study in one command: its plan, its jobs (child processes in slots), CUDA MPS, and
the study itself."""
