"""``python -m pvhdet <subcommand> ...`` (also ``torchrun -m pvhdet ...``): the ``pvhdet`` command."""

from pvhdet.cli import main

main()
