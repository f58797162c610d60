"""sepcasadi: strap-on separation dynamics on CasADi."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("sepcasadi")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+local"
