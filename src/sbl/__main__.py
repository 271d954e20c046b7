"""``python -m sbl`` is the ``sbl`` command."""

from sbl.cli import main

main()
