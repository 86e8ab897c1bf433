name: pointmass         # a tiny probe task (not from the study) for fast tests of the whole pipeline
model: gymnasium        # ignored for this task
episode_length: 50
solver_iterations: 0
ls_iterations: 0
