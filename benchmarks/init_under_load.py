"""Per-call times of a vmapped network initialisation (an actor and twin critics, 256 x 256
layers, 5 seeds) on a loaded CPU, each variant in a fresh process:

- ``rlbench``: rlbench's orthogonal initialiser (each QR one matrix at a time) with rlbench's
  one OpenBLAS thread (``rlbench/runtime/blas_threads.py``);
- ``rlbench_openblas_per_core``: the same with OpenBLAS's default, a thread per core;
- ``control``: no LAPACK call at all (as many 256 x 256 matrix products, vmapped alike): where a
  variant's calls match the control's, their slow calls are the load's, not the initialiser's;
- ``jax``: JAX's own initialiser (a batched LAPACK QR, which jaxlib 0.10 splits over the thread
  pool it then waits from).

Other processes keep every core busy meanwhile, as a loaded CI machine does.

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

    from rlbench.core.networks import MLP, TwinQ

    if which == "rlbench":
        net, q = MLP((256, 256), 12), TwinQ((256, 256))
        fn = lambda k: (net.init(k, jnp.zeros(17)), q.init(k, jnp.zeros(17), jnp.zeros(6)))
    elif which == "jax":
        ortho = jax.nn.initializers.orthogonal()
        fn = lambda k: [ortho(jax.random.fold_in(k, i), (256, 256)) for i in range(6)]
    else:  # the control: no LAPACK, about the arithmetic of six 256 x 256 QRs

        def fn(k):
            a = jax.random.normal(k, (6, 256, 256))
            return jnp.tanh(a @ a) @ a

    f = jax.jit(jax.vmap(fn))
    keys = jax.random.split(jax.random.PRNGKey(0), 5)
    jax.block_until_ready(f(keys))
    times = []
    for i in range(calls):
        t0 = time.perf_counter()
        jax.block_until_ready(f(keys + i))
        times.append(time.perf_counter() - t0)
    return [float(x) for x in np.asarray(times)]


VARIANTS = {  # name -> (what is initialised, OPENBLAS_NUM_THREADS or None for rlbench's)
    "rlbench": ("rlbench", None),
    "rlbench_openblas_per_core": ("rlbench", str(os.cpu_count() or 2)),
    "control": ("control", None),
    "jax": ("jax", None),
}


def _child(name, calls, queue):
    which, blas_threads = VARIANTS[name]
    if blas_threads is not None:  # before rlbench or SciPy is imported in this process
        os.environ["OPENBLAS_NUM_THREADS"] = blas_threads
    queue.put(per_call_times(which, calls))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--calls", type=int, default=100)
    p.add_argument(
        "--timeout", type=float, default=300, help="seconds before a variant counts as hung"
    )
    p.add_argument(
        "--variants", default=",".join(VARIANTS), help=f"comma-separated, of {', '.join(VARIANTS)}"
    )
    p.add_argument(
        "--load", type=int, default=None, help="processes spinning meanwhile (default: one a core)"
    )
    p.add_argument("--out", default=None)
    args = p.parse_args(argv)
    variants = [v for v in args.variants.split(",") if v]
    unknown = [v for v in variants if v not in VARIANTS]
    if args.load is not None and args.load < 0:
        p.error(f"--load: {args.load}; allowed: 0 or more processes")
    if unknown or not variants:
        p.error(f"--variants: {', '.join(unknown) or 'none given'}; allowed: {', '.join(VARIANTS)}")
    os.environ.setdefault("JAX_PLATFORMS", "cpu")
    import numpy as np

    from rlbench.storage.provenance import environment_record

    # spawned, not forked: this process has imported JAX, and a fork of a process whose XLA
    # thread pools exist can hang in the child whatever the initialiser
    ctx = mp.get_context("spawn")
    stop = ctx.Event()
    load = (os.cpu_count() or 2) if args.load is None else args.load
    burners = [ctx.Process(target=_burn, args=(stop,)) for _ in range(load)]
    for b in burners:
        b.start()
    rows = []
    try:
        for name in variants:
            queue = ctx.Queue()
            child = ctx.Process(target=_child, args=(name, args.calls, queue))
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
                    "variant": name,
                    "openblas_threads": VARIANTS[name][1] or os.environ.get("OPENBLAS_NUM_THREADS"),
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
        from rlbench.storage.results import write_json

        write_json(args.out, record)
    return record


if __name__ == "__main__":
    main()
