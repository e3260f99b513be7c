"""simulate: the physics of the wet clutch (friction evaluation, thermal models, contact)."""
