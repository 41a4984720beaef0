# Owns: `python3 -m silodem.figures DIR` (what `silodem figures DIR` runs).
# Not here: the figures and the driver (figures/__init__.py).
import sys

from . import main

sys.exit(main())
