"""The pure building blocks every algorithm shares: operators (GAE, targets, updates), running
statistics, the replay buffer, networks, and the one place seeds are vmapped (``parallel``)."""
