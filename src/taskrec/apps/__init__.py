"""What users run: the command line, batch runs, the HTML report, the 3-D viewer, plots and
progress. Nothing below this package imports it."""
