"""The demo: the main job on the embedded default, headless or in a window.

Modules
-------
headless
    ``run_headless(out)``: corpus, model, reactions, scripted study and analysis into one folder.
reactions
    ``render_reactions(model, out)``: the four conditions as one video with sound and a sheet.
window
    ``run_window_demo(out)``: two trials of the real session in the desktop window.
studies
    The studies they run.
"""
