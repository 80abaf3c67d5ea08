"""Test-session set-up shared by tests/ and the notebooks run under nbval.

Figures written while testing go to a temporary folder, so a test run leaves figures/
as committed (``./run figures`` is what regenerates figures/).
"""

import os
import tempfile

if "WHOLEBODY_FIGURES_DIR" not in os.environ:
    os.environ["WHOLEBODY_FIGURES_DIR"] = tempfile.mkdtemp(prefix="wholebody-figures-")
