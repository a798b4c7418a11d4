"""The scenarios shipped with jettison: the standard case, its variants, examples."""
