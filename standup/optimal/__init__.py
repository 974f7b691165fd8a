"""The energy-optimal reference motion (direct transcription, IPOPT) and its evaluation column."""
