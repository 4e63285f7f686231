"""Core layer: errors, units, signal names, file I/O, interrupts, constants and the version.

Every other layer may import from here; nothing here imports from another layer.
"""
