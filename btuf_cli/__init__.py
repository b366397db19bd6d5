"""The `btuf` command line."""
