"""The public contract of jettison: topics, messages, the participant base, MCAP reading."""
