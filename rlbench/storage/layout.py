"""A run directory's layout: the one place every file of a run is named (``runs/<date>/<time>_
<algo>_<env>/`` as rlbench.run writes it, and what the checks, videos and robustness add)."""

CONFIG = "config.yaml"  # the resolved configuration, its first line the command
METRICS = "metrics.csv"  # one row per seed and iteration (committed copies: .xz, or .gz)
METRICS_COMPRESSED = ("metrics.csv.xz", "metrics.csv.gz")
SUMMARY = "summary.json"  # final returns, wall-clock, device, versions, commit, command
POLICY = "policy.msgpack"  # each seed's final acting parameters
POLICY_DIGEST = "policy.sha256"  # a committed run kept without its policy file: its digest
CHECKPOINT = "checkpoint"  # orbax's folder: the whole state, for resuming
RUN_LOG = "run.log"  # the console's lines
TENSORBOARD = "tb"  # tb/seed_<i>/
LOCK = ".lock"  # the process writing the directory
GYMNASIUM_EVAL = "gymnasium_eval.json"  # rlbench.evaluate --gymnasium
EPISODES = "gymnasium_episodes.npz"  # the first Gymnasium episode of every seed
ROBUSTNESS = "robustness.json"  # rlbench.robustness
VIDEOS = "videos"  # seed_<i>.mp4, mosaic.mp4, mosaic.png
MOSAIC = "mosaic.mp4"
MOSAIC_STILL = "mosaic.png"


def seed_video(i: int) -> str:
    """Seed (trial) i's video in ``VIDEOS``."""
    return f"seed_{i}.mp4"


# a study directory (rlbench.study): one run directory per configuration beside these
STUDY = "study.json"  # the plan, the command and every session's jobs and timeline
RENDER = "render.json"  # what the rendering probe found (rlbench.video --probe)
REPORT = "report.md"  # and report.html, with the figures beside them
COSTS = "costs.json"  # what its runs cost, for the next study's predictions (studies.costs)
