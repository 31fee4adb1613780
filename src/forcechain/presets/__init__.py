"""TOML presets shipped with forcechain (SPEC §10)."""
