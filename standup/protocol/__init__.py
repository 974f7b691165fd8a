"""The paper's protocol: grid, resumable sweep, backends, calibration, best of N, reproduce, compare."""
