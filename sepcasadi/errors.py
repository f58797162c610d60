"""Errors shared by the studies (bad input lives in ``config.loader``)."""


class NumericalFailure(RuntimeError):
    """A study's numerics failed (IPOPT not converged, compiled code disagrees, ...).

    The command line reports it as such and exits 1; it is never a result.
    """
