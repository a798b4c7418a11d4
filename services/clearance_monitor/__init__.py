"""A clearance monitor attached by topics alone, as a third party would write it."""
