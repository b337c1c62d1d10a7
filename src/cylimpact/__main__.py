"""`python -m cylimpact`: the command line (cylimpact.cli)."""

import sys

from cylimpact.cli import main

if __name__ == "__main__":
    sys.exit(main())
