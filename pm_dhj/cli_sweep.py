"""Subcommands of the sweep stage (filled in with the sweep)."""


def add_parsers(sub):
    return sub
