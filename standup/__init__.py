"""standup: power-aware humanoid stand-up motions (Elibol et al.), from model to robot."""

__version__ = "0.1.0"
