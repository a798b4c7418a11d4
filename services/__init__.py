"""The services that take part in a run."""
