"""flexsat FMUs and co-simulation (not built yet: see the open issues)."""
