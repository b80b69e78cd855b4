"""Subcommands of ``robokin``: one module each (NAME, HELP, add_arguments, run)."""
