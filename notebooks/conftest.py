"""nbval collects every notebook here. Notebook 06 (the doorway) solves the periodic stride
and the doorway's whole continuation: about 14 minutes on 2 cores."""
