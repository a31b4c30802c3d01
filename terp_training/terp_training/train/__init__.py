"""Training: configs, the two learners, runs with checkpoints/resumption, held-out evaluation."""
