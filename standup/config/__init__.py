"""The configuration: packaged defaults (defaults.toml) overlaid with a user file into a frozen Config of
typed sections (sections.py declares every key's unit, range, choices and doc; load.py loads and checks)."""
