name: halfcheetah       # Gymnasium HalfCheetah-v4 semantics
model: gymnasium        # gymnasium (its half_cheetah.xml) | brax (Brax's port)
episode_length: 1000
solver_iterations: 0    # 0 keeps the model file's constraint-solver iterations
ls_iterations: 0
