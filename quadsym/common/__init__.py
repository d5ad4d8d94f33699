"""Foundation shared by every room: errors, number checks, argument parsing, output files, Markdown.

May import only the standard library, NumPy and itself. Everything else may import it.
"""
