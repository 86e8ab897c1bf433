# @package env
# The constraint solver as the model files set it (MuJoCo's 100 Newton and 50 line-search
# iterations): what Gymnasium steps, and what the parity tests check.
solver_iterations: 0
ls_iterations: 0
