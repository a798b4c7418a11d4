"""The live view: the run in Foxglove as it goes (`jettison run --live`)."""
