"""The one exception type for errors a user can cause (bad file, bad GLSL, bad option)."""
from __future__ import annotations


class BrdfxError(Exception):
    """An input error with its location: printed by the CLI as one line, exit status 2.

    `line` and `column` are 1-based and count lines of the whole file (not of a
    section), so an editor can jump straight to them.
    """

    def __init__(self, message: str, file: str | None = None,
                 line: int | None = None, column: int | None = None):
        super().__init__(message)
        self.message = message
        self.file = file
        self.line = line
        self.column = column

    def located(self, file: str | None = None, line: int | None = None,
                column: int | None = None) -> "BrdfxError":
        """Fill in the location parts that are still unknown (returns self)."""
        self.file = self.file or file
        self.line = self.line if self.line is not None else line
        self.column = self.column if self.column is not None else column
        return self

    def __str__(self) -> str:
        if self.file is None and self.line is None:
            return self.message   # an option or a call, not a place in a file
        where = ["<input>" if self.file is None else one_line_name(self.file)]
        if self.line is not None:
            where.append(str(self.line))
            if self.column is not None:
                where.append(str(self.column))
        return ":".join(where) + ": " + self.message


def one_line_name(name) -> str:
    """A file name as one line of a message or a comment: control characters (a
    newline in a name) escaped, and the empty name as ''."""
    name = str(name)
    if name == "":
        return "''"
    if any(ch < " " or ch == "\x7f" for ch in name):
        return name.encode("unicode_escape").decode("ascii")
    return name
