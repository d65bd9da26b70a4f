"""Task and scene specifications: objects, symbolic states and their geometry, robot start, goal."""
