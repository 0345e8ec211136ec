"""flexsat attitude-controller, sensor and microthruster models (not built yet: see the open issues)."""
