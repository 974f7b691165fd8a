"""The configuration: packaged defaults (defaults.toml) overlaid with a user file, validated at load."""
