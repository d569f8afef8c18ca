"""pneumo.ModelError: every failure of the C++ API, with its location as fields."""


class ModelError(Exception):
    """A model that does not load, a bad parameter or option, a failed run.

    str(e) is what the command line prints (``file:line:col: error: message`` with the
    source line and a caret). The fields:

    - ``kind``: "model", "parameter", "solver", "option", "io", "stopped" or "internal";
    - ``message``: the message alone;
    - ``file``, ``line``, ``column``: where it is in the model text ("" and 0 when it has no
      place there, as for a solver failure away from any equation);
    - ``instance_path``: the component or variable concerned, when known ("" otherwise);
    - ``notes``: secondary locations, (file, line, column, message) tuples;
    - ``time``: for solver failures, the simulation time reached.
    """

    def __init__(self, formatted, message=None, kind="internal", file="", line=0, column=0,
                 instance_path="", notes=(), time=0.0):
        super().__init__(formatted)
        self.formatted = formatted
        self.message = formatted if message is None else message
        self.kind = kind
        self.file = file
        self.line = line
        self.column = column
        self.instance_path = instance_path
        self.notes = list(notes)
        self.time = time

    def __reduce__(self):
        # Picklable, so an error in a Dask worker arrives whole at the client.
        return (_rebuild, (self.formatted, self.message, self.kind, self.file, self.line,
                           self.column, self.instance_path, self.notes, self.time))


def _rebuild(*fields):
    return ModelError(*fields)
