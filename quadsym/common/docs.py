"""Docstring parts written once: a parameter described the same way in many functions.

A docstring line that holds only ``{{name}}`` (or ``{{a, b, c}}``) is replaced by the
block ``name`` (the blocks ``a``, ``b``, ``c`` in that order), indented as that line is;
``{{Parameters: a, b}}`` (or any numpydoc section) also writes the section's heading (as SciPy's ``doccer`` and Matplotlib's ``interpd`` do).
The function itself is returned unchanged.
"""

__all__ = ["shared_doc"]


def shared_doc(**blocks):
    """Decorator filling ``{{name}}`` lines of a docstring with the shared ``blocks``.

    Parameters
    ----------
    **blocks : str
        ``name=text``; ``text`` is unindented numpydoc (e.g. a parameter and its
        description on the next line, indented by 4).

    Returns
    -------
    callable
        The decorator; it raises ``KeyError`` for a ``{{name}}`` it was not given.
    """

    def fill(obj):
        lines = []
        for line in (obj.__doc__ or "").splitlines():
            stripped = line.strip()
            if stripped.startswith("{{") and stripped.endswith("}}"):
                indent = line[: len(line) - len(line.lstrip())]
                names = stripped[2:-2]
                if ":" in names:
                    section, names = names.split(":", 1)
                    lines += [indent + section.strip(), indent + "-" * len(section.strip())]
                for name in names.split(","):
                    lines.extend(indent + part if part else "" for part in blocks[name.strip()].splitlines())
            else:
                lines.append(line)
        obj.__doc__ = "\n".join(lines)
        return obj

    return fill
