"""The applications on top of the renderer: the command line, the interactive viewer, legends,
image output and the embedded demo."""
