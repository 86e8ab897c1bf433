# @package env
# The constraint solver capped at 4 Newton and 8 line-search iterations: 3.1x to 4.7x faster per
# step on an H100 (benchmarks/results/physics_h100_solver_4x8.json); the returns in
# docs/results.md say what it changes. Every GPU preset uses it; solver=model undoes it.
solver_iterations: 4
ls_iterations: 8
