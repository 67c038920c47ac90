"""The demo: the main job on the embedded default, headless or in a window."""
