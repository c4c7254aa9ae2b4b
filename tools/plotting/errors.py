"""The error every plotting command reports the same way: PlotError, bad input whose message
becomes the one stderr line "regrasp-plot: error: <message>" (cli.run_main prints it)."""

PROG = "regrasp-plot"


class PlotError(Exception):
    """Bad input: the message becomes the one stderr line."""


def one_line(text):
    """text with every run of whitespace (newlines included) folded into one space."""
    return " ".join(str(text).split())
