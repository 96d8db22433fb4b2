"""omffd.aero: the aerodynamic stand-in (OpenAeroStruct) of the seed paper's Section V."""

from omffd._lazy import lazy_namespace

__all__, __getattr__, __dir__ = lazy_namespace(__name__, {})
