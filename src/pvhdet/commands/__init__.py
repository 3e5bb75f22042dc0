"""The subcommands of ``pvhdet``, one module per verb (``main(cfg)`` each; the table is :data:`pvhdet.cli.COMMANDS`),
and :mod:`.build`, how they assemble parts from a composed config."""
