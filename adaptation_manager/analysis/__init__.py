"""Analysis: from the current models and observations, whether and why to adapt (pure logic)."""
