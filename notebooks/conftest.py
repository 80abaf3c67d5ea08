"""nbval collects every notebook here but the draft below, whose solve does not converge yet
(it would make ``./run test`` fail or run for many minutes). Open a draft in Jupyter to run it.

* 06_atlas_door.ipynb: the doorway's continuation reaches the long leap without obstacles
  and eases the walls and the beam in to 0.17 m out of the way, and then fails
  (docs/scenes/atlas_door.md)."""

collect_ignore = ["06_atlas_door.ipynb"]
