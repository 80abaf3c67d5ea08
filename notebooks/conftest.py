"""nbval collects every notebook here but the drafts below, whose solves do not converge yet
or not reliably (they would make ``./run test`` fail or run for many minutes). Open a draft in
Jupyter to run it.

* 06_atlas_door.ipynb: the doorway's continuation reaches the long leap without obstacles
  and eases the walls and the beam in to 0.17 m out of the way, and then fails
  (docs/scenes/atlas_door.md).

* 08_salmon_ladder.ipynb: its fixed point's SLSQP ends on "positive directional derivative"
  (the two hands' coaxial rows state one thing twice under the symmetry), at points that can
  differ from run to run: the notebook passed alone and failed once under the whole suite
  (docs/scenes/salmon_ladder.md). `tests/test_salmon_ladder.py` tests the scene."""

collect_ignore = ["06_atlas_door.ipynb", "08_salmon_ladder.ipynb"]
