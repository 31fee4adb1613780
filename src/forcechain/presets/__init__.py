"""TOML presets shipped with forcechain (docs/guide.md#presets)."""
