"""Operators: thin glue between Blender and the navcell core."""
