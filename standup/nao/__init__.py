"""NAO itself: one vocabulary of its joints, the sensor log, export, the qi client, a simulated robot."""
