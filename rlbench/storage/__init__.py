"""A run directory and its files: the layout (``layout``), reading and writing them (``results``),
claiming a directory (``rundir``), checkpoints and provenance."""
