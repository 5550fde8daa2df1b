"""Physical checks of a parameter set and of a plan, reported as findings.

A :class:`Finding` says what is wrong in plain words, with a stable ``code`` a script can test and the
``mode`` it concerns ('glide', 'climb', 'power' or None for the plan as a whole).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Finding"]


@dataclass(frozen=True)
class Finding:
    """One finding of a physical check.

    Attributes
    ----------
    mode : str or None
        'glide', 'climb', 'power', or None when it concerns the plan as a whole.
    code : str
        Stable identifier, e.g. 'drag-negative', 'optimum-on-grid-edge'.
    message : str
        One line in plain words, with the numbers behind it.
    """

    mode: str | None
    code: str
    message: str

    def to_dict(self) -> dict:
        return {"mode": self.mode, "code": self.code, "message": self.message}
