"""``faultkin.Moments``: weighted moments (m, h, S) of objects on link frames (EM eqs. 8–13)."""

from ._core import Moments

__all__ = ["Moments"]
