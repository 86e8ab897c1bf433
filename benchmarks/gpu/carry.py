"""What a GPU call will carry, said before it is made, and a refusal in one line above the limit.

  python benchmarks/gpu/carry.py .whl .gl .revision     # the paths the call names in its carry

A call carries the checkout (every tracked file, and every untracked one git does not ignore)
and the ignored paths it names, 64 MiB in all. This adds them up as the call would, biggest
parts first, and exits 1 with one line naming the total and the limit where they do not fit;
``--limit`` sets another (a plan that must leave room for what its runs bring back).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LIMIT_MIB = 64.0


def checkout_files(root: str = ROOT) -> list[str]:
    """The checkout's files a call sends: tracked ones and untracked ones git does not ignore."""
    listed = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=root,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return [p for p in listed.split("\0") if p and os.path.isfile(os.path.join(root, p))]


def path_bytes(path: str) -> int:
    """Bytes of a file, or of every file under a folder."""
    if os.path.isfile(path):
        return os.path.getsize(path)
    return sum(os.path.getsize(os.path.join(d, f)) for d, _, files in os.walk(path) for f in files)


def parts(carried: list[str], root: str = ROOT) -> list[tuple[str, int]]:
    """(what, bytes): benchmarks/results/, the rest of the checkout, then each carried path."""
    files = checkout_files(root)
    results = sum(
        os.path.getsize(os.path.join(root, p)) for p in files if p.startswith("benchmarks/results/")
    )
    checkout = sum(os.path.getsize(os.path.join(root, p)) for p in files)
    out = [("benchmarks/results/", results), ("the rest of the checkout", checkout - results)]
    for c in carried:
        where = os.path.join(root, c)
        if not os.path.exists(where):
            raise SystemExit(f"carry.py: {c}: no such path in the checkout")
        out.append((c, path_bytes(where)))
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("carry", nargs="*", help="the ignored paths the call names in its carry")
    p.add_argument("--limit", type=float, default=LIMIT_MIB, help="MiB (default 64)")
    args = p.parse_args(argv)
    found = parts(args.carry)
    total = sum(b for _, b in found) / 2**20
    detail = ", ".join(f"{what} {b / 2**20:.1f}" for what, b in found)
    if total > args.limit:
        print(
            f"carry.py: the call would carry {total:.1f} MiB ({detail}), over its "
            f"{args.limit:g} MiB: remove a superseded result or carry fewer wheels",
            file=sys.stderr,
        )
        return 1
    print(f"carries {total:.1f} MiB of {args.limit:g} MiB: {detail}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
