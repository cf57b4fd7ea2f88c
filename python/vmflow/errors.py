"""The one exception type of the package."""


class Error(Exception):
    """A vmflow failure: a bad pipeline (the message is vmflow's file:line:col errors), a
    run that stopped, a file that is not what it should be."""


Error.__module__ = "vmflow"   # what a traceback names: vmflow.Error, as documented
