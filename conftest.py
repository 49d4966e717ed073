"""Collection rules for the whole repository (read wherever pytest is started from).

The notebooks' jupytext twins ``notebooks/NN_*.py`` are for readable diffs: nbval runs
the ``.ipynb`` files, and the twins are never imported (``--doctest-modules`` would
otherwise execute each notebook a second time, at collection, where one failing
assert stops the whole suite).  ``tests/test_notebooks.py`` checks that each twin
holds the same cells as its notebook.
"""

collect_ignore_glob = ["notebooks/*.py"]
