"""The sagittal NAO model files (packaged as standup._urdf)."""
