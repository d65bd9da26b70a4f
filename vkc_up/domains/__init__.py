"""unified-planning problem builders for the VKC and conventional encodings, and task generators."""
