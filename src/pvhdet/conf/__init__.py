"""The packaged Hydra config tree: the defaults of every command (a project adds its own ./conf, see conf/README.md)."""
