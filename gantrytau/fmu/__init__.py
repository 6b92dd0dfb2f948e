"""The controller and plant FMUs: variable tables, build, and the co-simulation master."""
