"""Layer 2, learners: the registry of learner families, our fast TQC, Lagrange multipliers,
the cost-carrying replay buffer and the training callbacks."""
