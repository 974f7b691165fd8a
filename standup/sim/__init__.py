"""The stand-up simulator: one compiled control step, and the Gymnasium environment around it."""
