# Keeps a GPU call under the 64 MiB a call may carry: the committed videos, policies and figures
# under benchmarks/results/ (about 38 MB; nothing on the GPU host reads them) leave the working
# tree before the call and come back after it. Run from the repository root, on this machine:
#   bash benchmarks/gpu/stash.sh out     before a run call (then carry .whl and .revision)
#   bash benchmarks/gpu/stash.sh in      after it; `git status` is clean again
set -e
archive=${STASH:-/tmp/rlbench_results_stash.tar}
case "$1" in
out)
  git ls-files benchmarks/results | grep -E '\.(mp4|png)$|policy\.msgpack$' > "$archive.list"
  tar cf "$archive" -T "$archive.list"
  xargs rm -f < "$archive.list"
  echo "stashed $(wc -l < "$archive.list") files in $archive; the tree now carries" \
    "$(git ls-files -z | xargs -0 du -cb 2>/dev/null | tail -1 | cut -f1) bytes"
  ;;
in)
  tar xf "$archive" --skip-old-files  # a file rewritten since "out" (a redrawn report) stays
  git status --short
  ;;
*)
  echo "usage: bash benchmarks/gpu/stash.sh out|in" >&2
  exit 2
  ;;
esac
