"""Task planners as unified-planning engines (LAPKT width search), Fast Downward presets, the result schema."""
