"""`python -m gantrytau.cli`: the same as the `gantrytau` command."""
import sys

from gantrytau.cli import main

sys.exit(main())
