"""Entry point of the plotting package: /usr/bin/python3 tools/plot DIR."""

import os
import sys

if not __package__:  # run as a folder: import the package by its name from its parent folder
    sys.path[0] = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    from plot.app import main
else:
    from .app import main

sys.exit(main(sys.argv))
