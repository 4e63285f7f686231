"""Application layer: the CLI, the per-command pipeline, console output and the demo.

The only layer that prints, writes result sets and sets a process exit status.
"""
