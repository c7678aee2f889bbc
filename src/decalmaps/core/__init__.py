"""The data model: surfaces and their attributes, mesh readers, built-in shapes, colours, errors.

The bottom of the dependency order: nothing here imports another part of decalmaps.
"""
