"""What every benchmark records about where it ran, and its markdown table."""

from __future__ import annotations

import threading


def environment_record(argv) -> dict:
    from rlbench.storage.provenance import environment_record as record

    return record(argv)


def markdown_table(rows: list[dict], columns: list[str], missing: str = "None") -> str:
    def fmt(x):
        if isinstance(x, float):
            return f"{x:,.3f}" if abs(x) < 100 else f"{x:,.0f}"
        return missing if x is None else str(x)

    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(fmt(r.get(c, "")) for c in columns) + " |" for r in rows]
    return "\n".join(lines)


def print_table(rows: list[dict], columns: list[str]) -> None:
    print(markdown_table(rows, columns))


_HYDRA = threading.Lock()  # hydra's global state is not thread-safe


def compose(overrides: list[str]):
    """(RunConfig, algorithm config) exactly as ``python -m rlbench.run <overrides>`` builds them."""
    from rlbench.config import hydra as cli

    with _HYDRA:
        return cli.build(list(overrides))[:2]


def add_overrides_argument(parser) -> None:
    """``--overrides "a=1 b=2"``: hydra overrides applied after every preset's own (a list)."""
    parser.add_argument(
        "--overrides",
        default="",
        type=str.split,
        help="hydra overrides added to every preset, space-separated",
    )


def program_bytes(compiled) -> int | None:
    """Device memory one compiled program needs at its peak (arguments + outputs + temporaries,
    less what is donated), from XLA's own memory analysis; None where the backend gives none."""
    try:
        m = compiled.memory_analysis()
    except Exception:  # noqa: BLE001 - not every backend implements it
        return None
    if m is None:
        return None
    return int(
        m.argument_size_in_bytes
        + m.output_size_in_bytes
        + m.temp_size_in_bytes
        - m.alias_size_in_bytes
    )


def timed(fn, make_args, repeats: int) -> list[float]:
    """Wall-clock of ``fn(*make_args())`` to ``block_until_ready``, ``repeats`` times; the arguments
    are built afresh (outside the timing) for each call, so donated inputs are never reused."""
    import time

    import jax

    times = []
    for _ in range(repeats):
        args = jax.block_until_ready(make_args())
        t0 = time.perf_counter()
        jax.block_until_ready(fn(*args))
        times.append(time.perf_counter() - t0)
    return times
