"""nbval collects every notebook here but the drafts below, whose solves do not converge
reliably yet (they would make ``./run test`` fail or run for many minutes). Open a draft in
Jupyter to run it."""

collect_ignore = ["05_atlas_running.ipynb"]
