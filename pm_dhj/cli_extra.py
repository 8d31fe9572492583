"""Parsers of the subcommands beyond jacobian/selections (filled in by later stages)."""


def add_parsers(sub):
    return sub
