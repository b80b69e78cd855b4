"""The command line interface (``robokin``)."""
