"""Where a study's time went: one row per run, one bar per phase (waiting for a slot, compiling,
training, the Gymnasium check, the video, the robustness evaluation), from the timeline ``rlbench.study`` records in
study.json, and the study's whole wall-clock beside the seed study's hours of trials."""

from __future__ import annotations

PHASES = (  # (name, colour); "compile" and "train" split the train job at its "compiled" mark
    ("waiting", "#d9d9d9"),
    ("compile", "#fdae6b"),
    ("train", "#3182bd"),
    ("check", "#31a354"),
    ("video", "#756bb1"),
    ("robustness", "#e6550d"),
)


def bars(row: dict) -> list[tuple[str, float, float]]:
    """One run's timeline entry -> [(phase, start s, end s)] in the order drawn."""
    out = []
    train = row.get("train")
    if train and train[0] is not None:
        out.append(("waiting", row.get("queued", 0.0), train[0]))
        split = row.get("compiled", train[0])
        end = train[1] if train[1] is not None else split
        out += [("compile", train[0], split), ("train", split, end)]
    for phase in ("check", "video", "robustness"):
        span = row.get(phase)
        if span and span[0] is not None and span[1] is not None:
            out.append((phase, span[0], span[1]))
    return [b for b in out if b[2] > b[1]]


def predicted_ends(row: dict) -> tuple[float, float] | None:
    """Where a run's prediction (``rlbench.studies.costs``, in its timeline row) put the end of
    its compiling and of its training: seconds since the session began, from its start."""
    p, train = row.get("predicted"), row.get("train")
    if not p or not train or train[0] is None:
        return None
    return train[0] + p["compile_s"], train[0] + p["compile_s"] + p["train_s"]


def draw(session: dict, seed_study_hours: float, title: str, path: str) -> str | None:
    """The figure for one session of a study (its ``timeline``, ``seconds`` and ``device``);
    None where the session ran nothing."""
    rows = session.get("timeline") or {}
    if not rows:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    from rlbench.storage.results import write_png

    labels = list(rows)
    fig, (ax, total) = plt.subplots(
        2, 1, figsize=(9, 1.2 + 0.45 * len(labels) + 1.3), height_ratios=[len(labels) + 1, 1.6]
    )
    colour = dict(PHASES)
    predicted = False
    for i, label in enumerate(labels):
        for phase, a, b in bars(rows[label]):
            ax.barh(i, (b - a) / 60, left=a / 60, color=colour[phase], height=0.6)
        ends = predicted_ends(rows[label])
        if ends:  # the predicted compile and training, outlined over the measured bars
            predicted = True
            start = rows[label]["train"][0]
            ax.barh(i, (ends[1] - start) / 60, left=start / 60, height=0.8, fill=False, ls="--")
            ax.plot([ends[0] / 60] * 2, [i - 0.4, i + 0.4], color="black", lw=0.8)
    ax.set_yticks(range(len(labels)), labels)
    ax.invert_yaxis()
    ax.set_xlabel("minutes since the study started")
    handles = [Patch(color=c, label=p) for p, c in PHASES]
    if predicted:
        handles.append(Patch(fill=False, ls="--", label="predicted compile + train"))
    ax.legend(
        handles=handles,
        ncol=5,
        loc="lower left",
        bbox_to_anchor=(0, 1.0),
        fontsize=8,
        frameon=False,
    )
    fig.suptitle(title, fontsize=10)
    minutes = session["seconds"] / 60
    total.barh([1, 0], [minutes, 60 * seed_study_hours], color=["#3182bd", "#bdbdbd"])
    total.set_xscale("log")
    total.set_xlim(left=min(1.0, minutes / 2))
    total.set_yticks(
        [1, 0], [f"this study: {minutes:.1f} min", f"seed study's trials: {seed_study_hours:.0f} h"]
    )
    total.set_xlabel("minutes (log scale)")
    fig.tight_layout()
    try:
        write_png(path, fig, dpi=110)
    finally:
        plt.close(fig)
    return path
