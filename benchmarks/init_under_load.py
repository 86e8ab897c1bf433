"""Per-call times of a vmapped network initialisation on a loaded CPU: rlbench's orthogonal
initialiser (each QR one matrix at a time) against JAX's own (a batched LAPACK QR, which jaxlib
0.10 splits over the thread pool it then waits from). Other processes keep every core busy
meanwhile, as a loaded CI machine does.

  python benchmarks/init_under_load.py --calls 100 --out benchmarks/results/init_under_load_cpu.json
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _burn(stop):
    x = 0.0
    while not stop.is_set():
        for i in range(100_000):
            x += i * 1e-9


def per_call_times(which: str, calls: int) -> list[float]:
    import jax
    import jax.numpy as jnp
    import numpy as np

    from rlbench.networks import MLP, TwinQ

    if which == "rlbench":
        net, q = MLP((256, 256), 12), TwinQ((256, 256))
        fn = lambda k: (net.init(k, jnp.zeros(17)), q.init(k, jnp.zeros(17), jnp.zeros(6)))
    else:
        ortho = jax.nn.initializers.orthogonal()
        fn = lambda k: [ortho(jax.random.fold_in(k, i), (256, 256)) for i in range(6)]
    f = jax.jit(jax.vmap(fn))
    keys = jax.random.split(jax.random.PRNGKey(0), 5)
    jax.block_until_ready(f(keys))
    times = []
    for i in range(calls):
        t0 = time.perf_counter()
        jax.block_until_ready(f(keys + i))
        times.append(time.perf_counter() - t0)
    return [float(x) for x in np.asarray(times)]


def _child(which, calls, queue):
    queue.put(per_call_times(which, calls))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--calls", type=int, default=100)
    p.add_argument(
        "--timeout", type=float, default=300, help="seconds before a variant counts as hung"
    )
    p.add_argument("--out", default=None)
    args = p.parse_args(argv)
    os.environ.setdefault("JAX_PLATFORMS", "cpu")
    import numpy as np

    from rlbench.provenance import environment_record

    # spawned, not forked: this process has imported JAX, and a fork of a process whose XLA
    # thread pools exist can hang in the child whatever the initialiser
    ctx = mp.get_context("spawn")
    stop = ctx.Event()
    burners = [ctx.Process(target=_burn, args=(stop,)) for _ in range(os.cpu_count() or 2)]
    for b in burners:
        b.start()
    rows = []
    try:
        for which in ("rlbench", "jax"):
            queue = ctx.Queue()
            child = ctx.Process(target=_child, args=(which, args.calls, queue))
            t0 = time.perf_counter()
            child.start()
            child.join(args.timeout)
            hung = child.is_alive()
            if hung:
                child.kill()
            times = [] if hung else queue.get()
            t = np.asarray(times) if times else np.asarray([np.nan])
            rows.append(
                {
                    "initialiser": which,
                    "calls": args.calls,
                    "hung": hung,
                    "wall_s": time.perf_counter() - t0,
                    "median_s": float(np.median(t)),
                    "max_s": float(np.max(t)),
                    "calls_over_1s": int((t > 1.0).sum()),
                }
            )
            print(json.dumps(rows[-1]), flush=True)
    finally:
        stop.set()
        for b in burners:
            b.join()
    record = {**environment_record(sys.argv), "load_processes": len(burners), "results": rows}
    if args.out:
        from rlbench.results import write_json

        write_json(args.out, record)
    return record


if __name__ == "__main__":
    main()
