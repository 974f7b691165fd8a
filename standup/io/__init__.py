"""Reading and writing files safely: one-line input errors, atomic writes, bounded CSV and TOML input."""
