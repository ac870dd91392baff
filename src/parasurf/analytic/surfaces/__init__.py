"""The chapter's surfaces, one module per family (revolution, quadrics, sweep, ruled, Coons, patches, mug)."""
