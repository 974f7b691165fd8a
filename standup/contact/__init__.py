"""Contact simulation in MuJoCo: model, servos, run, verdict and agreement with our model."""
