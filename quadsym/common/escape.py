"""Names are data, never code: the safe name rule, and one escape function per language text reaches.

A design's (or vehicle's) name comes from a file the user may not have written. It is
restricted to :data:`NAME_RULE` when the design is built (:func:`check_name`), and, as a
second wall, every place that writes text from a design into another language goes
through the function for that language here:

- C: :func:`c_comment` (inside ``/* ... */``) and :func:`c_string` (a string literal);
- Markdown: :func:`markdown_text` (running text, headings, table cells) and
  :func:`markdown_code` (an inline code span);
- TOML: :func:`toml_string` (a basic string, quotes included);
- file names: :func:`file_name`.

Each function's result is valid in its language whatever the input, so a name that
somehow escaped the rule still cannot close a comment, start a preprocessor line, add a
Markdown heading or table cell, or end a TOML string.
"""

import re

from quadsym.common.docs import shared_doc
from quadsym.common.errors import ParameterError

#: The parameter every escape takes, documented once.
_TEXT = shared_doc(text="text : object\n    The text (``str()`` of it is written).")

__all__ = ["NAME_RULE", "check_name", "c_comment", "c_string", "markdown_text", "markdown_code", "toml_string",
           "file_name"]

#: What a design or vehicle name may be: 1 to 64 ASCII letters, digits, ``_``, ``.``, ``-``, starting with a
#: letter or a digit.
NAME_RULE = "1 to 64 characters of A-Z a-z 0-9 _ . - starting with a letter or digit"

_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.\-]{0,63}")


def check_name(what, value):
    """``value`` if it is a safe name (:data:`NAME_RULE`); else :class:`ParameterError` naming ``what``.

    Parameters
    ----------
    what : str
        The parameter's name, for the message (``"design name"``).
    value : object
        The name.

    Returns
    -------
    str
        ``value``, unchanged.

    Raises
    ------
    ParameterError
        If ``value`` is not a str matching :data:`NAME_RULE`.

    Examples
    --------
    >>> check_name("design name", "my-quad_2")
    'my-quad_2'
    """
    if not isinstance(value, str) or _NAME.fullmatch(value) is None:
        shown = value if not isinstance(value, str) or len(value) <= 40 else value[:40] + "..."
        raise ParameterError(what, shown, NAME_RULE)
    return value


def _printable_ascii(text, replacement="?"):
    """``text`` with every character outside printable ASCII (and every line break) replaced."""
    return "".join(c if " " <= c <= "~" else replacement for c in str(text))


@_TEXT
def c_comment(text):
    """``text`` made safe inside a C block comment: one line, printable ASCII, no ``*/``, ``/*`` or trigraph.

    {{Parameters: text}}

    Returns
    -------
    str
        Text to place between ``/*`` and ``*/``.

    Examples
    --------
    >>> c_comment("x */ int evil; /*")
    'x * / int evil; / *'
    """
    out = _printable_ascii(text)
    while "*/" in out or "/*" in out:
        out = out.replace("*/", "* /").replace("/*", "/ *")
    # "??/" is a trigraph for a backslash under -std=c99: break every "??".
    while "??" in out:
        out = out.replace("??", "? ?")
    return out


@_TEXT
def c_string(text):
    """``text`` as a C string literal, quotes included: printable ASCII kept, everything else an octal escape.

    ``?`` is escaped too, so that no trigraph forms (``-std=c99`` enables them).

    {{Parameters: text}}

    Returns
    -------
    str
        A C string literal, quotes included.

    Examples
    --------
    >>> c_string('a"b\\n')
    '"a\\\\"b\\\\012"'
    """
    out = []
    for byte in str(text).encode("utf-8", "surrogatepass"):
        c = chr(byte)
        if c in '"\\?':
            out.append("\\" + c)
        elif " " <= c <= "~":
            out.append(c)
        else:
            out.append(f"\\{byte:03o}")
    return '"' + "".join(out) + '"'


_MARKDOWN_SPECIAL = re.compile(r"([\\`*_{}\[\]()#+\-.!|<>&~])")


@_TEXT
def markdown_text(text):
    """``text`` as literal Markdown text on one line: line breaks folded, every punctuation that means something
    escaped with a backslash (CommonMark), so it cannot start a heading, a list, a table cell, a link or HTML.

    {{Parameters: text}}

    Returns
    -------
    str
        Markdown that renders as ``text`` (line breaks folded).

    Examples
    --------
    >>> markdown_text("a|b\\n# c")
    'a\\\\|b \\\\# c'
    """
    return _MARKDOWN_SPECIAL.sub(r"\\\1", " ".join(str(text).split()))


@_TEXT
def markdown_code(text):
    """``text`` as an inline Markdown code span, backticks included: one line, fenced by more backticks than
    the longest run inside (CommonMark 6.1), ``|`` escaped so that the span stays one table cell.

    {{Parameters: text}}

    Returns
    -------
    str
        An inline code span, backticks included.

    Examples
    --------
    >>> markdown_code("crazyflie")
    '`crazyflie`'
    >>> markdown_code("a`b")
    '`` a`b ``'
    """
    body = " ".join(str(text).split()).replace("|", "\\|")
    longest = max((len(run) for run in re.findall(r"`+", body)), default=0)
    fence = "`" * (longest + 1)
    if longest or body.startswith(" ") or body.endswith(" "):
        body = f" {body} "
    return f"{fence}{body}{fence}"


@_TEXT
def toml_string(text):
    """``text`` as a TOML basic string, quotes included (TOML 1.0 escapes; control characters as ``\\uXXXX``).

    {{Parameters: text}}

    Returns
    -------
    str
        A TOML basic string, quotes included.

    Examples
    --------
    >>> toml_string('a"b\\n')
    '"a\\\\"b\\\\n"'
    """
    named = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}
    out = []
    for c in str(text):
        if c in named:
            out.append(named[c])
        elif c < " " or c == "\x7f" or "\ud800" <= c <= "\udfff":
            out.append(f"\\u{ord(c):04X}")
        else:
            out.append(c)
    return '"' + "".join(out) + '"'


def file_name(text, default="design"):
    """``text`` as one safe file-name component: ``[A-Za-z0-9_.-]`` only, no leading dot, at most 64 characters.

    Parameters
    ----------
    text : object
        The name (``str()`` of it is used).
    default : str, optional
        What is returned when nothing of ``text`` is left.

    Returns
    -------
    str
        The file-name component.

    Examples
    --------
    >>> file_name("../etc/passwd")
    'etc_passwd'
    """
    out = re.sub(r"[^A-Za-z0-9_.\-]+", "_", str(text)).lstrip("._")[:64]
    return out or default
