"""The one base class of errors in what a user asked for, kept free of heavy imports so that the
command line can recognise them without importing torch or the priors."""


class UserError(Exception):
    """A config that cannot run, a prior that cannot answer, an unusable cache, runs that clash:
    the message names the problem and the fix, and is the whole report (no traceback)."""


class CheckpointMismatch(UserError, ValueError):
    """A checkpoint that cannot resume with what is here now (weights it names changed or went
    missing): resuming would mix two runs, so the run stops and says how to go on."""


class RunRefused(SystemExit):
    """How ``llmhrl train``'s Hydra task ends on a :class:`UserError`: Hydra turns any other
    exception into a traceback. Its code is the one ``Error: ...`` line; the command line prints
    it and exits with status 2, as for every user's error."""
