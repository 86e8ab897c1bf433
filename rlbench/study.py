"""``python -m rlbench.study study=paper|tuned|quick|FILE.yaml [seeds=N] [out_dir=DIR]
[per_device=K] [algo.*=... env.*=...] [resume=STUDY_DIR]`` (``rlbench-study``): the whole study
in one command (``rlbench.studies``): every run, its Gymnasium check, robustness and video, then
the report that answers the study.
"""

from __future__ import annotations

import sys

from rlbench.runtime import entry
from rlbench.studies.study import __doc__ as STUDY_DOC
from rlbench.studies.study import start


def main(argv: list[str] | None = None) -> None:
    argv = list(sys.argv[1:] if argv is None else argv)
    if any(a in ("-h", "--help") for a in argv):
        print(STUDY_DOC)
        return
    done = "interrupted; finished runs and the last checkpoints are intact"
    record = entry.run(start, argv, interrupted=done)
    if record.get("failed"):
        sys.exit(1)


if __name__ == "__main__":
    main()
