name: hopper            # Gymnasium Hopper-v4 semantics
model: gymnasium        # gymnasium (its hopper.xml, RK4) | brax (Brax's port)
episode_length: 1000
solver_iterations: 0    # 0 keeps the model file's constraint-solver iterations
ls_iterations: 0
